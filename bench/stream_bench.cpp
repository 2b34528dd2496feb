// Streamed meshing's costs (engine/region/stream_mesh.h), in a binary of
// its own because it counts every heap allocation (operator new below):
//
// - StreamMesh/heap/MODE/FIELD/BRICK: the peak heap bytes stream_mesh
//   holds with one brick in flight on a grid of 3³ bricks (the middle one
//   has every halo), per cell of a brick's copy — the figure the estimate
//   stream_mesh_brick_bytes must bound. MODE 0 uniform, 1 adaptive
//   (tolerance 1); FIELD 0 random (every cell active), 1 gyroid, 2 sphere.
// - StreamMesh/time/MODE and Whole/time/MODE: stream_mesh into memory
//   against mesh_region of the whole grid, on a gyroid 128³, same run.
//
//   build/bench/isoray_stream_bench --benchmark_counters_tabular=true

#include <benchmark/benchmark.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "engine/region/mesh_adaptive_region.h"
#include "engine/region/stream_mesh.h"
#include "engine/volume/generate_volume.h"

namespace {

std::atomic<std::size_t> g_heap{0};
std::atomic<std::size_t> g_peak{0};

void* counted(void* p) {
    if (!p) throw std::bad_alloc();
    const std::size_t now = g_heap += malloc_usable_size(p);
    std::size_t peak = g_peak.load();
    while (now > peak && !g_peak.compare_exchange_weak(peak, now)) {
    }
    return p;
}
void uncounted(void* p) {
    if (!p) return;
    g_heap -= malloc_usable_size(p);
    std::free(p);
}
void* aligned(std::size_t n, std::align_val_t a) {
    void* p = nullptr;
    if (posix_memalign(&p, std::max(sizeof(void*), std::size_t(a)), n ? n : 1) != 0)
        throw std::bad_alloc();
    return counted(p);
}

}  // namespace

void* operator new(std::size_t n) { return counted(std::malloc(n ? n : 1)); }
void* operator new[](std::size_t n) { return counted(std::malloc(n ? n : 1)); }
void* operator new(std::size_t n, std::align_val_t a) { return aligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a) { return aligned(n, a); }
void operator delete(void* p) noexcept { uncounted(p); }
void operator delete[](void* p) noexcept { uncounted(p); }
void operator delete(void* p, std::size_t) noexcept { uncounted(p); }
void operator delete[](void* p, std::size_t) noexcept { uncounted(p); }
void operator delete(void* p, std::align_val_t) noexcept { uncounted(p); }
void operator delete[](void* p, std::align_val_t) noexcept { uncounted(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { uncounted(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { uncounted(p); }

namespace isoray {
namespace {

std::string field_spec(int field, int n) {
    const std::string size = std::to_string(n);
    if (field == 0) return "gen:random:" + size + ":seed=3";
    if (field == 1) return "gen:gyroid:" + size;
    return "gen:sphere:" + size;
}

StreamMeshParams params_for(bool adaptive, double iso, int brick) {
    StreamMeshParams p;
    if (adaptive) {
        AdaptiveRegionParams ap;
        ap.adaptive = {.isovalue = iso, .tolerance = 1.0, .close_boundary = true,
                       .policy = ExecutionPolicy::Sequential};
        ap.brick = brick;
        p.mesh = ap;
    } else {
        p.mesh = DualContourParams{.isovalue = iso, .close_boundary = true,
                                   .policy = ExecutionPolicy::Sequential};
        p.brick = brick;
    }
    return p;
}

class NullSink final : public MeshSink {
public:
    void add_vertices(std::span<const Eigen::Vector3d>, std::span<const std::uint64_t>) override {}
    void add_faces(std::span<const std::array<std::uint32_t, 3>>,
                   std::span<const std::array<std::uint32_t, 4>>) override {}
};

void BM_StreamHeap(benchmark::State& state) {
    const bool adaptive = state.range(0) == 1;
    const int brick = int(state.range(2));
    // close_boundary adds a cell each side: 3 bricks of cells a side.
    const GeneratedVolume g = generate_volume(field_spec(int(state.range(1)), 3 * brick - 1));
    const VolumeSource source(g.volume.view());
    StreamMeshParams p = params_for(adaptive, g.default_isovalue, brick);
    p.max_bytes = stream_mesh_brick_bytes(brick, g.volume.view().dtype, adaptive);
    source.value_range();
    std::size_t peak = 0;
    for (auto _ : state) {
        NullSink sink;
        const std::size_t before = g_heap.load();
        g_peak = before;
        const StreamMeshStats st = stream_mesh(source, p, sink);
        peak = g_peak.load() - before;
        benchmark::DoNotOptimize(st.vertices);
    }
    const double copy = std::pow(brick + 2.0 * (adaptive ? kBrickHalo : 1), 3);
    state.counters["peak_MiB"] = double(peak) / (1 << 20);
    state.counters["per_copy_cell"] = double(peak) / copy;
    state.counters["estimate_MiB"] = double(p.max_bytes) / (1 << 20);
}
BENCHMARK(BM_StreamHeap)
    ->Name("StreamMesh/heap")
    ->ArgsProduct({{0}, {0, 1, 2}, {32, 64}})
    ->ArgsProduct({{1}, {0, 1, 2}, {16, 32}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

void BM_StreamTime(benchmark::State& state) {
    const bool adaptive = state.range(0) == 1;
    const GeneratedVolume g = generate_volume("gen:gyroid:128");
    const VolumeSource source(g.volume.view());
    StreamMeshParams p = params_for(adaptive, g.default_isovalue, adaptive ? 32 : 64);
    if (adaptive)
        std::get<AdaptiveRegionParams>(p.mesh).adaptive.policy = ExecutionPolicy::Parallel;
    else
        std::get<DualContourParams>(p.mesh).policy = ExecutionPolicy::Parallel;
    source.value_range();
    for (auto _ : state) {
        MeshCollector sink;
        stream_mesh(source, p, sink);
        benchmark::DoNotOptimize(sink.mesh.points_world.data());
    }
}
BENCHMARK(BM_StreamTime)->Name("StreamMesh/time")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_WholeTime(benchmark::State& state) {
    const bool adaptive = state.range(0) == 1;
    const GeneratedVolume g = generate_volume("gen:gyroid:128");
    const VolumeSource source(g.volume.view());
    const StreamMeshParams p = params_for(adaptive, g.default_isovalue, adaptive ? 32 : 64);
    const CellBox grid = cell_grid(g.volume.view().geometry, true);
    source.value_range();
    for (auto _ : state) {
        RegionMesh m;
        if (adaptive) {
            AdaptiveRegionParams ap = std::get<AdaptiveRegionParams>(p.mesh);
            ap.adaptive.policy = ExecutionPolicy::Parallel;
            m = mesh_region(source, grid, ap);
        } else {
            DualContourParams dp = std::get<DualContourParams>(p.mesh);
            dp.policy = ExecutionPolicy::Parallel;
            m = mesh_region(source, grid, dp);
        }
        benchmark::DoNotOptimize(m.mesh.points_world.data());
    }
}
BENCHMARK(BM_WholeTime)->Name("Whole/time")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace isoray

BENCHMARK_MAIN();
