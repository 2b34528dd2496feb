// Extraction on the same inputs: Marching Cubes (the uniform baseline) and
// uniform dual contouring with either vertex placement, at 1 and 2 threads.
//
// Benchmarks `Extract/mc`, `Extract/dual_projected` and
// `Extract/dual_diagonal`, args (shape, res, threads): res is the samples
// per axis of a generator (ignored, 0, for the NRRD files), threads the TBB
// worker limit. Counters: cells per second (SetItemsProcessed, all
// (nx−1)(ny−1)(nz−1) cells), triangles, vertices, minor page faults per
// iteration, and for the dual benchmarks `ratio_to_mc`.
//
// `ratio_to_mc` = this benchmark's wall time / the wall time of Marching
// Cubes on the same input and thread count, **measured in the same run,
// interleaved**: every iteration of a dual benchmark first runs MC once
// outside the benchmark's timer (PauseTiming), and both runs are timed with
// steady_clock; the ratio is of the sums over the iterations, so both sides
// see the same load of a shared machine. `mc_ref_ms` is that MC time per
// iteration, `mc_ref_page_faults` its page faults.
//
// As in marching_cubes_bench.cpp, each iteration allocates its output
// afresh, so first-touch page faults are part of every time (`page_faults`
// per iteration). How many there are depends on glibc's heap state: the
// `Extract/mc` rows, which run first, can take a page fault per 4 KiB of
// output, while the interleaved MC reference, run right after a dual
// extraction freed its large blocks (which raises glibc's mmap threshold),
// takes none; on a VM that alone can make the two MC times differ 2–3×.
// For a like-for-like comparison of the rows, keep freed memory in the heap
// as marching_cubes_bench.cpp describes (GLIBC_TUNABLES with
// glibc.malloc.mmap_threshold and glibc.malloc.trim_threshold set to
// 4294967295).

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdint>
#include <exception>
#include <map>
#include <string>
#include <utility>

#include "engine/baselines/marching_cubes.h"
#include "engine/dual_contour.h"
#include "engine/generate_volume.h"
#include "engine/read_volume.h"
#include "octree/parallel.h"

namespace isoray {
namespace {

enum Shape : int { Sphere = 0, Gyroid = 1, Nut = 2, Brainsmall = 3 };

struct Input {
    Volume volume;
    double isovalue = 0.0;  // field units
    std::string name;
};

Input load_file(const char* file, double fallback_isovalue) {
    const std::string path = std::string(ISORAY_SHARED_DATA_DIR) + "/" + file;
    LoadedVolume v = read_volume(path);
    return {std::move(v.volume),
            v.suggested_isovalue.value_or(fallback_isovalue), file};
}

Input load(int shape, int res) {
    // The fallbacks are the headers' suggested isovalues (nut: the metal;
    // brainsmall: the skin of the head).
    if (shape == Nut) return load_file("nut.nhdr", 127.5);
    if (shape == Brainsmall) return load_file("brainsmall.nhdr", 30.5);
    const std::string spec =
        std::string(shape == Sphere ? "gen:sphere:" : "gen:gyroid:") +
        std::to_string(res);
    GeneratedVolume g = generate_volume(spec);
    return {std::move(g.volume), g.default_isovalue, spec};
}

// Inputs are built once per (shape, res) and kept for the whole run, so
// generation and file reading stay out of the timings.
const Input& input(int shape, int res) {
    static std::map<std::pair<int, int>, Input> cache;
    auto it = cache.find({shape, res});
    if (it == cache.end())
        it = cache.emplace(std::pair{shape, res}, load(shape, res)).first;
    return it->second;
}

std::int64_t cell_count(const VolumeView& view) {
    const Eigen::Vector3i& d = view.dims();
    return std::int64_t{d.x() - 1} * (d.y() - 1) * (d.z() - 1);
}

// Minor page faults of this process so far (Linux/POSIX getrusage).
long minor_page_faults() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_minflt;
}

double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                         start)
        .count();
}

enum class Method { Mc, DualProjected, DualDiagonal };

void BM_Extract(benchmark::State& state, Method method) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int threads = int(state.range(2));
    const Input* in = nullptr;
    try {
        in = &input(shape, res);
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return;
    }
    const VolumeView view = in->volume.view();
    const ThreadLimit limit(threads);
    const DualContourParams dual{
        .isovalue = in->isovalue,
        .placement = method == Method::DualDiagonal ? PlacementMode::Diagonal
                                                    : PlacementMode::Projected,
        .faces = FaceKind::Triangles,
        .close_boundary = false,
        .policy = ExecutionPolicy::Parallel};
    const MarchingCubesParams mc{.isovalue = in->isovalue};
    std::size_t triangles = 0, vertices = 0;
    double own_seconds = 0.0, mc_seconds = 0.0;
    long own_faults = 0, mc_faults = 0;
    for (auto _ : state) {
        if (method != Method::Mc) {
            // The MC reference run, outside the benchmark's timer.
            state.PauseTiming();
            const long f0 = minor_page_faults();
            const auto t0 = std::chrono::steady_clock::now();
            {
                const MarchingCubesResult r = marching_cubes(view, mc);
                benchmark::DoNotOptimize(r.mesh.triangles.data());
                benchmark::ClobberMemory();
            }
            mc_seconds += seconds_since(t0);
            mc_faults += minor_page_faults() - f0;
            state.ResumeTiming();
        }
        const long f0 = minor_page_faults();
        const auto t0 = std::chrono::steady_clock::now();
        {
            const IndexedMesh mesh = method == Method::Mc
                                         ? marching_cubes(view, mc).mesh
                                         : dual_contour(view, dual).mesh;
            triangles = mesh.triangles.size();
            vertices = mesh.points_world.size();
            benchmark::DoNotOptimize(mesh.triangles.data());
            benchmark::ClobberMemory();
        }
        own_seconds += seconds_since(t0);
        own_faults += minor_page_faults() - f0;
    }
    const double iterations = double(state.iterations());
    state.SetItemsProcessed(state.iterations() * cell_count(view));
    state.SetLabel(in->name);
    state.counters["triangles"] = double(triangles);
    state.counters["vertices"] = double(vertices);
    state.counters["page_faults"] = double(own_faults) / iterations;
    if (method != Method::Mc) {
        state.counters["ratio_to_mc"] = own_seconds / mc_seconds;
        state.counters["mc_ref_ms"] = mc_seconds / iterations * 1e3;
        state.counters["mc_ref_page_faults"] = double(mc_faults) / iterations;
    }
}

// Thread counts vary fastest, so that the 1- and 2-thread runs of one input
// are adjacent in the report.
void extract_args(benchmark::internal::Benchmark* b) {
    for (int shape : {Sphere, Gyroid})
        for (int res : {128, 256})
            for (int threads : {1, 2}) b->Args({shape, res, threads});
    for (int shape : {Nut, Brainsmall})
        for (int threads : {1, 2}) b->Args({shape, 0, threads});
}

void register_extract_benchmarks() {
    const std::pair<const char*, Method> methods[] = {
        {"Extract/mc", Method::Mc},
        {"Extract/dual_projected", Method::DualProjected},
        {"Extract/dual_diagonal", Method::DualDiagonal}};
    for (const auto& [name, method] : methods)
        benchmark::RegisterBenchmark(name, BM_Extract, method)
            ->ArgNames({"shape", "res", "threads"})
            ->Apply(extract_args)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
}

const bool registered = (register_extract_benchmarks(), true);

}  // namespace
}  // namespace isoray
