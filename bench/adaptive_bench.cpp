// Adaptive octree dual contouring against the uniform exact dual mesh on
// the same inputs, at the tolerances of the acceptance table.
//
// `Adaptive/contour`, args (shape, res, tol_percent, threads): tol_percent
// is the tolerance in hundredths of a voxel. Each iteration runs the
// uniform mesher (extract, Method::Dual: projected placement, triangles) outside the
// timer and then Method::Adaptive inside it, both timed with steady_clock,
// so `ratio_to_uniform` (adaptive wall time / uniform wall time, sums over
// the iterations) compares two runs made side by side under the same load.
// Counters: triangles and `triangle_ratio` (adaptive / uniform), and the
// per-stage milliseconds of AdaptiveContourStats::seconds — `fine_ms` (the
// uniform mesh it starts from, with quads and vertex cells), `octree_ms`
// (indexing + build_octree), `place_ms` (coarse vertices by ray
// intersection), `connect_ms` (polygons and the quad split) — and the
// octree's leaf count.
//
// `Adaptive/max_leaf`, args (shape, res, max_leaf_cells, tol_percent), 2
// threads: the adaptive mesh with leaves of at most max_leaf_cells finest
// cells against no limit (outside the timer): `triangle_ratio`
// (limited / unlimited) and `ratio_to_unlimited` (wall time). What a leaf
// limit for meshing by bricks would cost.
//
// `Adaptive/embedded`, the same args: the embedded adaptive mesh (the
// default) against the plain one (`embedded = false`) on the same input,
// the plain run outside the timer: `ratio_to_plain` (embedded wall time /
// plain wall time), `triangle_ratio` (embedded / plain) and `plain_ms`.

#include <benchmark/benchmark.h>

#include <chrono>
#include <exception>
#include <variant>

#include "bench/bench_inputs.h"
#include "engine/extract.h"

namespace isoray {
namespace {

using bench::seconds_since;

void BM_Adaptive(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const double tol = double(state.range(2)) / 100.0;
    const int threads = int(state.range(3));
    const bench::Input* in = bench::input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    const ExtractParams uniform{.isovalue = in->isovalue, .threads = threads};
    const ExtractParams adaptive{.isovalue = in->isovalue,
                                 .method = Method::Adaptive,
                                 .tolerance = tol,
                                 .threads = threads};
    std::size_t triangles = 0, uniform_triangles = 0, leaves = 0;
    double own = 0, reference = 0;
    AdaptiveContourStats::Seconds stage{};
    for (auto _ : state) {
        state.PauseTiming();
        auto t0 = std::chrono::steady_clock::now();
        {
            const ExtractResult r = extract(view, uniform);
            uniform_triangles = r.mesh.triangles.size();
            benchmark::DoNotOptimize(r.mesh.triangles.data());
        }
        reference += seconds_since(t0);
        state.ResumeTiming();
        t0 = std::chrono::steady_clock::now();
        {
            const ExtractResult r = extract(view, adaptive);
            const auto& a = std::get<AdaptiveContourStats>(r.stats.detail);
            triangles = r.mesh.triangles.size();
            leaves = a.octree.leaves;
            stage.fine_mesh += a.seconds.fine_mesh;
            stage.build_octree += a.seconds.build_octree;
            stage.place += a.seconds.place;
            stage.connect += a.seconds.connect;
            benchmark::DoNotOptimize(r.mesh.triangles.data());
        }
        own += seconds_since(t0);
    }
    const double ms = 1e3 / double(state.iterations());
    state.SetItemsProcessed(state.iterations() * bench::cell_count(view));
    state.SetLabel(in->name);
    state.counters["triangles"] = double(triangles);
    state.counters["uniform_triangles"] = double(uniform_triangles);
    state.counters["triangle_ratio"] =
        double(triangles) / double(uniform_triangles);
    state.counters["ratio_to_uniform"] = own / reference;
    state.counters["uniform_ms"] = reference * ms;
    state.counters["fine_ms"] = stage.fine_mesh * ms;
    state.counters["octree_ms"] = stage.build_octree * ms;
    state.counters["place_ms"] = stage.place * ms;
    state.counters["connect_ms"] = stage.connect * ms;
    state.counters["leaves"] = double(leaves);
}

void BM_AdaptiveEmbedded(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const double tol = double(state.range(2)) / 100.0;
    const bench::Input* in = bench::input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    ExtractParams params{.isovalue = in->isovalue,
                         .method = Method::Adaptive,
                         .tolerance = tol,
                         .threads = int(state.range(3))};
    std::size_t triangles = 0, plain_triangles = 0;
    double own = 0, reference = 0;
    for (auto _ : state) {
        state.PauseTiming();
        auto t0 = std::chrono::steady_clock::now();
        params.embedded = false;
        {
            const ExtractResult r = extract(view, params);
            plain_triangles = r.mesh.triangles.size();
            benchmark::DoNotOptimize(r.mesh.triangles.data());
        }
        reference += seconds_since(t0);
        state.ResumeTiming();
        t0 = std::chrono::steady_clock::now();
        params.embedded = true;
        {
            const ExtractResult r = extract(view, params);
            triangles = r.mesh.triangles.size();
            benchmark::DoNotOptimize(r.mesh.triangles.data());
        }
        own += seconds_since(t0);
    }
    state.SetItemsProcessed(state.iterations() * bench::cell_count(view));
    state.SetLabel(in->name);
    state.counters["triangles"] = double(triangles);
    state.counters["triangle_ratio"] = double(triangles) / double(plain_triangles);
    state.counters["ratio_to_plain"] = own / reference;
    state.counters["plain_ms"] = reference * 1e3 / double(state.iterations());
}

void BM_AdaptiveMaxLeaf(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int cap = int(state.range(2));
    const bench::Input* in = bench::input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    ExtractParams params{.isovalue = in->isovalue, .method = Method::Adaptive,
                         .tolerance = double(state.range(3)) / 100.0, .threads = 2};
    std::size_t triangles = 0, free_triangles = 0;
    double own = 0, reference = 0;
    for (auto _ : state) {
        state.PauseTiming();
        auto t0 = std::chrono::steady_clock::now();
        params.max_leaf_cells = 0;
        {
            const ExtractResult r = extract(view, params);
            free_triangles = r.mesh.triangles.size();
            benchmark::DoNotOptimize(r.mesh.triangles.data());
        }
        reference += seconds_since(t0);
        state.ResumeTiming();
        t0 = std::chrono::steady_clock::now();
        params.max_leaf_cells = cap;
        {
            const ExtractResult r = extract(view, params);
            triangles = r.mesh.triangles.size();
            benchmark::DoNotOptimize(r.mesh.triangles.data());
        }
        own += seconds_since(t0);
    }
    state.SetLabel(in->name);
    state.counters["triangles"] = double(triangles);
    state.counters["triangle_ratio"] = double(triangles) / double(free_triangles);
    state.counters["ratio_to_unlimited"] = own / reference;
}

void max_leaf_args(benchmark::internal::Benchmark* b) {
    const std::pair<int, int> inputs[] = {
        {bench::Sphere, 128}, {bench::Torus, 128}, {bench::Gyroid, 128},
        {bench::Nut, 0}, {bench::Brainsmall, 0}};
    for (const auto& [shape, res] : inputs)
        for (int tol : {50, 200})
            for (int cap : {4, 8, 16, 32}) b->Args({shape, res, cap, tol});
}

void embedded_args(benchmark::internal::Benchmark* b) {
    const std::pair<int, int> inputs[] = {
        {bench::Sphere, 128}, {bench::Torus, 128}, {bench::Nut, 0},
        {bench::Brainsmall, 0}};
    for (const auto& [shape, res] : inputs)
        for (int tol : {50, 200}) b->Args({shape, res, tol, 2});
}

void adaptive_args(benchmark::internal::Benchmark* b) {
    const std::pair<int, int> inputs[] = {
        {bench::Sphere, 128}, {bench::Torus, 128}, {bench::MarschnerLobb, 64},
        {bench::Nut, 0},      {bench::Brainsmall, 0}};
    for (const auto& [shape, res] : inputs)
        for (int tol : {10, 25, 50, 100})
            for (int threads : {1, 2}) b->Args({shape, res, tol, threads});
}

const bool registered = [] {
    benchmark::RegisterBenchmark("Adaptive/contour", BM_Adaptive)
        ->ArgNames({"shape", "res", "tol_percent", "threads"})
        ->Apply(adaptive_args)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("Adaptive/max_leaf", BM_AdaptiveMaxLeaf)
        ->ArgNames({"shape", "res", "max_leaf_cells", "tol_percent"})
        ->Apply(max_leaf_args)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    benchmark::RegisterBenchmark("Adaptive/embedded", BM_AdaptiveEmbedded)
        ->ArgNames({"shape", "res", "tol_percent", "threads"})
        ->Apply(embedded_args)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
    return true;
}();

}  // namespace
}  // namespace isoray
