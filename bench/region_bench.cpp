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
//
// `Region/chunked`, args (shape, res, brick, threads): a ChunkedMesher built
// over the whole grid (bricks in parallel at threads = 2) against
// dual_contour of the whole grid in the same iteration (`ratio_to_whole`),
// then 16 edits, each a ball of radius 8 samples around a random vertex of
// the mesh set alternately to the grid's minimum (carve) and maximum (fill),
// each followed by update(): `update_p50_ms`, `update_p95_ms` and the mean
// `remeshed` and `changed` bricks per edit. The edits work on a copy of the
// input, restored before every iteration. With adaptive = 1 (a fifth arg)
// the chunked mesher is the adaptive one (tolerance 0.5, same brick), and
// `brick_p50_ms` / `brick_p95_ms` time remeshing one brick holding surface
// alone at 1 thread: its leaves (decide_brick_leaves) and its faces
// (collapse_region, its neighbours' leaves as the mesher keeps them).
//
// `Region/adaptive`, args (shape, res, brick, threads): the whole grid
// meshed by the adaptive mesher brick by brick (mesh_region with
// AdaptiveRegionParams, tolerance 0.5, embedded triangles, closed
// boundary) — the timed work — against, in the same iteration,
// dual_contour (`ratio_to_uniform`) and adaptive_contour over the whole
// grid at once (`ratio_to_whole_adaptive`); `triangles_ratio` is the
// bricks' triangles over adaptive_contour's.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "bench/bench_inputs.h"
#include "engine/adaptive/adaptive_contour.h"
#include "engine/region/chunked_mesher.h"
#include "engine/region/mesh_adaptive_region.h"
#include "engine/region/mesh_region.h"

namespace isoray {
namespace {

using bench::seconds_since;

// The q-quantile (0 ≤ q ≤ 1) of ascending latencies in seconds, in ms; 0
// when there are none.
double quantile_ms(const std::vector<double>& sorted_seconds, double q) {
    if (sorted_seconds.empty()) return 0.0;
    const std::size_t n = sorted_seconds.size();
    return 1e3 * sorted_seconds[std::min(n - 1, std::size_t(q * double(n)))];
}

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
    const auto quantile = [&](double q) { return quantile_ms(latency, q); };
    state.SetLabel(in->name);
    state.counters["p50_ms"] = quantile(0.5);
    state.counters["p95_ms"] = quantile(0.95);
    state.counters["max_ms"] = quantile(1.0);
    state.counters["surface_bricks"] = double(latency.size());
    state.counters["bricks"] = double(bricks.size());
    state.counters["ratio_to_whole"] = own / whole;
}

void BM_RegionChunked(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int brick = int(state.range(2));
    const int threads = int(state.range(3));
    const bool adaptive = state.range(4) != 0;
    const bench::Input* in = bench::input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView original = in->volume.view();
    Volume work(original.geometry, original.dtype);
    const ValueRange range = value_range(original);
    DualContourParams params{.isovalue = in->isovalue, .close_boundary = true};
    params.policy = threads == 1 ? ExecutionPolicy::Sequential : ExecutionPolicy::Parallel;
    ChunkedMesherParams chunked{.mesh = params, .brick = brick};
    if (adaptive) {
        AdaptiveRegionParams a;
        a.adaptive = {.isovalue = in->isovalue, .tolerance = 0.5, .close_boundary = true,
                      .policy = params.policy};
        a.brick = brick;
        chunked.adaptive = a;
    }
    std::vector<double> latency, brick_latency;
    double own = 0, whole = 0, remeshed = 0, changed = 0;
    std::size_t edits = 0;
    for (auto _ : state) {
        state.PauseTiming();
        std::copy(original.data, original.data + work.bytes().size(), work.bytes().begin());
        VolumeSource source(work.view());
        auto t0 = std::chrono::steady_clock::now();
        std::vector<Eigen::Vector3d> centres;
        {
            const DualContourResult r = dual_contour(work.view(), params);
            whole += seconds_since(t0);
            std::mt19937 rng(7);
            std::uniform_int_distribution<std::size_t> pick(0, r.mesh.points_world.size() - 1);
            for (int e = 0; e < 16 && !r.mesh.points_world.empty(); ++e)
                centres.push_back((r.mesh.points_world[pick(rng)] - original.geometry.origin_world)
                                      .cwiseQuotient(original.geometry.spacing_world));
        }
        state.ResumeTiming();
        t0 = std::chrono::steady_clock::now();
        ChunkedMesher mesher(source, chunked);
        own += seconds_since(t0);
        state.PauseTiming();
        if (adaptive) {
            AdaptiveRegionParams one = *chunked.adaptive;
            one.adaptive.policy = ExecutionPolicy::Sequential;
            const CellBox grid = cell_grid(work.geometry(), true);
            for (std::size_t b = 0; b < mesher.brick_count(); ++b) {
                if (mesher.brick_mesh(b).mesh.triangles.empty()) continue;
                const CellBox& box = mesher.brick_box(b);
                std::vector<BrickLeaf> near;
                for (std::size_t n = 0; n < mesher.brick_count(); ++n) {
                    const CellBox& x = mesher.brick_box(n);
                    if (((x.lo.array() <= box.hi.array()) && (x.hi.array() >= box.lo.array())).all())
                        near.insert(near.end(), mesher.brick_leaves(n).leaves.begin(),
                                    mesher.brick_leaves(n).leaves.end());
                }
                const CellBox copy = brick_copy_cells(grid, box);
                t0 = std::chrono::steady_clock::now();
                const BrickLeaves l = decide_brick_leaves(source, box, one, range.min);
                const RegionMesh m =
                    detail::collapse_region(source, copy, box, near, one, range.min);
                brick_latency.push_back(seconds_since(t0));
                benchmark::DoNotOptimize(l.leaves.data());
                benchmark::DoNotOptimize(m.mesh.points_world.data());
            }
        }
        for (std::size_t e = 0; e < centres.size(); ++e) {
            const double value = e % 2 == 0 ? range.min : range.max;
            const Eigen::Vector3i lo = (centres[e].array() - 8).floor().cast<int>();
            const SampleBox box{lo, Eigen::Vector3i::Constant(17)};
            dispatch_dtype(work.dtype(), [&](auto tag) {
                using T = decltype(tag);
                auto s = work.samples<T>();
                const Eigen::Vector3i d = work.geometry().dims;
                for (int k = std::max(lo.z(), 0); k < std::min(lo.z() + 17, d.z()); ++k)
                    for (int j = std::max(lo.y(), 0); j < std::min(lo.y() + 17, d.y()); ++j)
                        for (int i = std::max(lo.x(), 0); i < std::min(lo.x() + 17, d.x()); ++i)
                            if ((Eigen::Vector3d(i, j, k) - centres[e]).norm() <= 8)
                                s[work.view().index(i, j, k)] = static_cast<T>(value);
            });
            source.samples_changed();
            t0 = std::chrono::steady_clock::now();
            const ChunkUpdate u = mesher.update(box);
            latency.push_back(seconds_since(t0));
            remeshed += double(u.remeshed.size());
            changed += double(u.changed.size());
            ++edits;
        }
        state.ResumeTiming();
    }
    std::sort(latency.begin(), latency.end());
    const auto quantile = [&](double q) { return quantile_ms(latency, q); };
    state.SetLabel(in->name);
    state.counters["ratio_to_whole"] = own / whole;
    state.counters["update_p50_ms"] = quantile(0.5);
    state.counters["update_p95_ms"] = quantile(0.95);
    state.counters["remeshed"] = edits ? remeshed / double(edits) : 0.0;
    state.counters["changed"] = edits ? changed / double(edits) : 0.0;
    if (adaptive) {
        std::sort(brick_latency.begin(), brick_latency.end());
        state.counters["brick_p50_ms"] = quantile_ms(brick_latency, 0.5);
        state.counters["brick_p95_ms"] = quantile_ms(brick_latency, 0.95);
    }
}

void BM_RegionAdaptive(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int brick = int(state.range(2));
    const int threads = int(state.range(3));
    const bench::Input* in = bench::input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    const VolumeSource source(view);
    const ExecutionPolicy policy =
        threads == 1 ? ExecutionPolicy::Sequential : ExecutionPolicy::Parallel;
    AdaptiveRegionParams params;
    params.adaptive = {.isovalue = in->isovalue, .tolerance = 0.5, .close_boundary = true,
                       .policy = policy};
    params.brick = brick;
    const CellBox grid = cell_grid(view.geometry, true);
    double own = 0, uniform = 0, whole = 0, tris = 0, whole_tris = 0;
    for (auto _ : state) {
        state.PauseTiming();
        auto t0 = std::chrono::steady_clock::now();
        {
            const DualContourResult r = dual_contour(
                view, {.isovalue = in->isovalue, .close_boundary = true, .policy = policy});
            benchmark::DoNotOptimize(r.mesh.points_world.data());
        }
        uniform += seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        {
            const AdaptiveContourResult r = adaptive_contour(view, params.adaptive);
            whole_tris = double(r.mesh.triangles.size());
        }
        whole += seconds_since(t0);
        state.ResumeTiming();
        t0 = std::chrono::steady_clock::now();
        const RegionMesh r = mesh_region(source, grid, params);
        own += seconds_since(t0);
        tris = double(r.mesh.triangles.size());
    }
    state.counters["ratio_to_uniform"] = own / uniform;
    state.counters["ratio_to_whole_adaptive"] = own / whole;
    state.counters["triangles_ratio"] = tris / whole_tris;
}

void chunked_args(benchmark::internal::Benchmark* b) {
    const std::pair<int, int> inputs[] = {
        {bench::Sphere, 256}, {bench::Gyroid, 128}, {bench::Brainsmall, 0}};
    for (int adaptive : {0, 1})
        for (const auto& [shape, res] : inputs)
            for (int threads : {1, 2}) b->Args({shape, res, 32, threads, adaptive});
}

void region_args(benchmark::internal::Benchmark* b) {
    const std::pair<int, int> inputs[] = {
        {bench::Sphere, 256}, {bench::Gyroid, 128}, {bench::Brainsmall, 0}};
    for (const auto& [shape, res] : inputs)
        for (int brick : {16, 32, 64})
            for (int threads : {1, 2}) b->Args({shape, res, brick, threads});
}

void adaptive_args(benchmark::internal::Benchmark* b) {
    const std::pair<int, int> inputs[] = {{bench::Sphere, 256}, {bench::Gyroid, 256},
                                          {bench::Nut, 0}, {bench::Brainsmall, 0}};
    for (const auto& [shape, res] : inputs)
        for (int brick : {32, 64}) b->Args({shape, res, brick, 2});
}

const bool registered = [] {
    benchmark::RegisterBenchmark("Region/bricks", BM_RegionBricks)
        ->ArgNames({"shape", "res", "brick", "threads"})
        ->Apply(region_args)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("Region/chunked", BM_RegionChunked)
        ->ArgNames({"shape", "res", "brick", "threads", "adaptive"})
        ->Apply(chunked_args)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("Region/adaptive", BM_RegionAdaptive)
        ->ArgNames({"shape", "res", "brick", "threads"})
        ->Apply(adaptive_args)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    return true;
}();

}  // namespace
}  // namespace isoray
