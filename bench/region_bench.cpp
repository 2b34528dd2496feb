// Region meshing by bricks against meshing the whole grid at once.
//
// `Region/bricks`, args (shape, res, brick, threads): the grid's cells cut
// into bricks of `brick`³ cells, each meshed by mesh_region (embedded
// triangles, closed boundary) and timed alone with steady_clock; the whole
// grid is meshed by dual_contour with the same params outside the timer in
// the same iteration. Counters over the bricks holding surface: `p50_ms`,
// `p95_ms`, `max_ms` (one brick's latency, the remesh cost of a chunk),
// `surface_bricks` and `bricks`; `ratio_to_whole` is the sum over all
// bricks over the whole-grid time (the cost of cutting: halos read and
// meshed again). threads = 1 runs the mesher sequentially. Every iteration
// after the first is warm (buffers and pages touched before).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "bench/bench_inputs.h"
#include "engine/region/mesh_region.h"

namespace isoray {
namespace {

using bench::seconds_since;

void BM_RegionBricks(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int brick = int(state.range(2));
    const int threads = int(state.range(3));
    const bench::Input* in = bench::input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    const VolumeSource source(view);
    DualContourParams params{.isovalue = in->isovalue, .close_boundary = true};
    params.policy = threads == 1 ? ExecutionPolicy::Sequential : ExecutionPolicy::Parallel;
    const CellBox grid = cell_grid(view.geometry, true);
    std::vector<CellBox> bricks;
    for (int z = grid.lo.z(); z < grid.hi.z(); z += brick)
        for (int y = grid.lo.y(); y < grid.hi.y(); y += brick)
            for (int x = grid.lo.x(); x < grid.hi.x(); x += brick) {
                const Eigen::Vector3i lo(x, y, z);
                bricks.push_back({lo, (lo.array() + brick).min(grid.hi.array())});
            }
    std::vector<double> latency;  // seconds, bricks holding surface
    double own = 0, whole = 0;
    for (auto _ : state) {
        state.PauseTiming();
        auto t0 = std::chrono::steady_clock::now();
        {
            const DualContourResult r = dual_contour(view, params);
            benchmark::DoNotOptimize(r.mesh.points_world.data());
        }
        whole += seconds_since(t0);
        latency.clear();
        state.ResumeTiming();
        for (const CellBox& b : bricks) {
            t0 = std::chrono::steady_clock::now();
            const RegionMesh r = mesh_region(source, b, params);
            const double s = seconds_since(t0);
            own += s;
            if (!r.mesh.triangles.empty()) latency.push_back(s);
            benchmark::DoNotOptimize(r.mesh.points_world.data());
        }
    }
    std::sort(latency.begin(), latency.end());
    const auto quantile = [&](double q) {
        return latency.empty()
                   ? 0.0
                   : 1e3 * latency[std::min(latency.size() - 1,
                                            std::size_t(q * double(latency.size())))];
    };
    state.SetLabel(in->name);
    state.counters["p50_ms"] = quantile(0.5);
    state.counters["p95_ms"] = quantile(0.95);
    state.counters["max_ms"] = latency.empty() ? 0.0 : 1e3 * latency.back();
    state.counters["surface_bricks"] = double(latency.size());
    state.counters["bricks"] = double(bricks.size());
    state.counters["ratio_to_whole"] = own / whole;
}

void region_args(benchmark::internal::Benchmark* b) {
    const std::pair<int, int> inputs[] = {
        {bench::Sphere, 256}, {bench::Gyroid, 128}, {bench::Brainsmall, 0}};
    for (const auto& [shape, res] : inputs)
        for (int brick : {16, 32, 64})
            for (int threads : {1, 2}) b->Args({shape, res, brick, threads});
}

const bool registered = [] {
    benchmark::RegisterBenchmark("Region/bricks", BM_RegionBricks)
        ->ArgNames({"shape", "res", "brick", "threads"})
        ->Apply(region_args)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    return true;
}();

}  // namespace
}  // namespace isoray
