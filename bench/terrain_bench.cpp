// The terrain example's costs (docs/terrain.md) on its default DEM and on a
// synthetic 4096² one (`synthetic4096:1`), against the uniform exact mesh
// of the same source in the same run.
//
// `Terrain/first_mesh`: the chunked world built from nothing (every sample
// evaluated, every chunk decided and meshed) against `mesh_region` of the
// whole grid with the uniform mesher (`ratio_to_uniform`: world time /
// uniform time, both timed with steady_clock in each iteration; the
// uniform mesh reads a source of its own, so neither warms the other's
// samples). Counters: triangles, uniform triangles, their ratio, chunks,
// and the chunks' two-sided distance to the trilinear surface of the
// sampled grid (`dist_p99`, `dist_max`, voxels; score_quality on the
// stitched mesh, once, outside the timer) with their crossing face pairs.
// `Terrain/step`: the 48 steps of the default circuit on one world built
// before the timer: p50 / p95 / max of the steps' milliseconds, chunks
// remeshed per step.
// `Terrain/frame`: the circuit as 960 frames with a budget of 8 ms each
// (TerrainWorld::frame): p50 / p95 / max of the frames' milliseconds, the
// frames a change takes from staging to commit, commits, jobs a frame.
// `Terrain/chunk`: each chunk with surface (about 100 spread evenly when
// there are more) meshed alone from the kept
// samples by mesh_region, one thread, at its ring's tolerance: from
// nothing, so the leaves of every chunk its copy reaches (up to 27) are
// decided too: p50 / p95 / max milliseconds. And, within the steps of the
// circuit at one thread, each step's milliseconds per chunk it remeshed
// (`in_step_` counters, default DEM only): what a chunk costs the chunked
// mesher.
//
// Run with --benchmark_filter=Terrain; `threads` is the thread count.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "engine/quality/score_quality.h"
#include "engine/region/mesh_adaptive_region.h"
#include "engine/region/mesh_region.h"
#include "engine/volume/cached_source.h"
#include "dem.h"
#include "fly_through.h"
#include "progress.h"
#include "octree/parallel.h"
#include "terrain_field.h"
#include "terrain_world.h"

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// 0: the default DEM as the example meshes it; 1: a synthetic 4096² DEM
// of 30 m pixels (terrain --synthetic 4096 --voxel 120 --exaggeration 4:
// 1024 × 1024 × 27 samples).
const terrain::TerrainField& field(int which = 0) {
    if (which == 1) {
        static const terrain::Dem dem = terrain::synthetic_dem(4096);
        static const terrain::TerrainField f(dem, {.exaggeration = 4, .voxel = 120});
        return f;
    }
    static const terrain::Dem dem = terrain::read_dem(
        std::string(TERRAIN_DATA_DIR) + "/luxembourg-elev.tif", {.nodata = terrain::NoData::Crop});
    static const terrain::TerrainField f(dem, {});
    return f;
}

void percentiles(benchmark::State& state, std::vector<double> values, const char* prefix,
                 const char* unit = "_ms") {
    const examples::Percentiles p = examples::percentiles(std::move(values));
    state.counters[std::string(prefix) + "p50" + unit] = p.p50;
    state.counters[std::string(prefix) + "p95" + unit] = p.p95;
    state.counters[std::string(prefix) + "max" + unit] = p.max;
}

void BM_FirstMesh(benchmark::State& state) {
    const isoray::ThreadLimit limit(int(state.range(0)));
    const auto& f = field(int(state.range(1)));
    const auto camera = terrain::circuit(f, 48).front();
    double own = 0, reference = 0;
    std::size_t triangles = 0, uniform = 0, chunks = 0;
    for (auto _ : state) {
        auto t0 = Clock::now();
        {
            const terrain::TerrainWorld world(f, {}, camera);
            triangles = world.triangles();
            chunks = world.mesher().brick_count();
        }
        own += ms_since(t0);
        state.PauseTiming();
        const isoray::FieldSource source(
            f.geometry(), [&f](const Eigen::Vector3d& p) { return f(p); });
        t0 = Clock::now();
        const auto u = isoray::mesh_region(source, isoray::cell_grid(f.geometry(), false),
                                           isoray::DualContourParams{});
        reference += ms_since(t0);
        uniform = u.mesh.triangles.size() + 2 * u.mesh.quads.size();
        state.ResumeTiming();
    }
    state.counters["triangles"] = double(triangles);
    state.counters["uniform_triangles"] = double(uniform);
    state.counters["triangle_ratio"] = double(triangles) / double(uniform);
    state.counters["ratio_to_uniform"] = own / reference;
    state.counters["chunks"] = double(chunks);
    // Accuracy of the last world, scored against the grid read whole (a
    // benchmark may hold it; the example never does).
    const terrain::TerrainWorld world(f, {}, camera);
    const isoray::Volume grid = isoray::read_box(
        world.source(), {Eigen::Vector3i::Zero(), f.geometry().dims});
    isoray::VolumeView view = grid.view();
    view.geometry = f.geometry();  // read_box keeps origin and spacing; box.lo is 0
    const isoray::QualityReport q =
        isoray::score_quality(world.mesher().stitched().mesh, {.volume = view, .isovalue = 0});
    state.counters["dist_p99"] = q.trilinear->two_sided.p99;
    state.counters["dist_max"] = q.trilinear->two_sided.max;
    state.counters["crossing_pairs"] = double(q.self_intersections.intersecting_face_pairs);
}

void BM_Step(benchmark::State& state) {
    const isoray::ThreadLimit limit(int(state.range(0)));
    const auto& f = field();
    const auto path = terrain::circuit(f, 48);
    std::vector<double> ms;
    double remeshed = 0;
    for (auto _ : state) {
        state.PauseTiming();
        terrain::TerrainWorld world(f, {}, path.front());
        state.ResumeTiming();
        for (const auto& c : path) {
            const terrain::FrameReport r = world.move_camera(c);
            ms.push_back(r.ms);
            remeshed += double(r.remeshed);
        }
    }
    percentiles(state, ms, "step_");
    state.counters["remeshed_per_step"] = remeshed / double(ms.size());
}

// The default fly-through: 960 frames of the circuit, each meshing for at
// most about `budget` ms; changes committed whole.
void BM_Frame(benchmark::State& state) {
    const isoray::ThreadLimit limit(int(state.range(0)));
    const double budget = double(state.range(1));
    const auto& f = field(int(state.range(2)));
    const auto path = terrain::circuit(f, 960);
    std::vector<double> ms, latency;
    double jobs = 0;
    for (auto _ : state) {
        state.PauseTiming();
        terrain::TerrainWorld world(f, {}, path.front());
        state.ResumeTiming();
        for (const auto& c : path) {
            const terrain::FrameReport r = world.frame(c, budget);
            ms.push_back(r.ms);
            jobs += double(r.jobs);
            if (r.committed) latency.push_back(double(r.latency_frames));
        }
    }
    percentiles(state, ms, "frame_");
    percentiles(state, latency, "latency_", "_frames");
    state.counters["commits"] = double(latency.size()) / double(state.iterations());
    state.counters["jobs_per_frame"] = jobs / double(ms.size());
}

void BM_Chunk(benchmark::State& state) {
    const isoray::ThreadLimit limit(int(state.range(0)));
    const auto& f = field(int(state.range(1)));
    const terrain::TerrainWorld world(f, {}, terrain::circuit(f, 48).front());
    // Every chunk with surface, or about 100 evenly spread when there are
    // more.
    std::vector<std::size_t> sample;
    for (std::size_t b = 0; b < world.mesher().brick_count(); ++b)
        if (world.mesher().brick_mesh(b).mesh.face_count() > 0) sample.push_back(b);
    const std::size_t stride = std::max<std::size_t>(1, sample.size() / 100);
    std::vector<double> ms;
    for (auto _ : state) {
        for (std::size_t i = 0; i < sample.size(); i += stride) {
            const std::size_t b = sample[i];
            isoray::AdaptiveRegionParams p;
            p.brick = 32;
            p.adaptive.tolerance = world.lod().tolerance(world.distance(world.mesher().brick_box(b)));
            p.adaptive.policy = isoray::ExecutionPolicy::Sequential;
            const auto t0 = Clock::now();
            const auto m = isoray::mesh_region(world.source(), world.mesher().brick_box(b), p);
            ms.push_back(ms_since(t0));
            benchmark::DoNotOptimize(m.mesh.triangles.data());
        }
    }
    percentiles(state, ms, "chunk_");
    state.counters["chunks"] = double(ms.size()) / double(state.iterations());
    if (state.range(1) != 0) return;  // the large world's steps take minutes at one thread
    terrain::TerrainWorld flying(f, {}, terrain::circuit(f, 48).front());
    std::vector<double> per_chunk;
    for (const auto& c : terrain::circuit(f, 48)) {
        const terrain::FrameReport r = flying.move_camera(c);
        if (r.remeshed > 0) per_chunk.push_back(r.ms / double(r.remeshed));
    }
    percentiles(state, per_chunk, "in_step_");
}

}  // namespace

BENCHMARK(BM_FirstMesh)->Name("Terrain/first_mesh")->ArgNames({"threads", "synthetic4096"})
    ->Args({1, 0})->Args({2, 0})->Args({2, 1})
    ->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Step)->Name("Terrain/step")->ArgName("threads")->Arg(2)
    ->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Frame)->Name("Terrain/frame")
    ->ArgNames({"threads", "budget_ms", "synthetic4096"})->Args({2, 8, 0})->Args({2, 8, 1})
    ->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Chunk)->Name("Terrain/chunk")->ArgNames({"threads", "synthetic4096"})
    ->Args({1, 0})->Args({1, 1})
    ->Iterations(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK_MAIN();
