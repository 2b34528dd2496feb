// simplify_mesh against the uniform exact mesh it starts from, on the same
// inputs.
//
// `Simplify/mesh`, args (shape, res, tol_percent): tol_percent is the
// tolerance in hundredths of a voxel. Each iteration extracts the uniform
// embedded mesh (Method::Dual, all threads) outside the timer and
// simplifies it inside (serial), both timed with steady_clock, so
// `ratio_to_uniform` (simplify wall time / uniform wall time, sums over the
// iterations) compares two runs made side by side under the same load.
// Counters: triangles, `triangle_ratio` (simplified / uniform),
// `uniform_ms`, and the collapses.

#include <benchmark/benchmark.h>

#include <chrono>

#include "bench/bench_inputs.h"
#include "engine/extract.h"
#include "engine/mesh/simplify_mesh.h"

namespace isoray {
namespace {

using bench::seconds_since;

void BM_Simplify(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const double tol = double(state.range(2)) / 100.0;
    const bench::Input* in = bench::input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    std::size_t triangles = 0, uniform_triangles = 0, collapses = 0;
    double own = 0, reference = 0;
    for (auto _ : state) {
        state.PauseTiming();
        auto t0 = std::chrono::steady_clock::now();
        const ExtractResult u =
            extract(view, {.isovalue = in->isovalue, .close_boundary = true});
        reference += seconds_since(t0);
        uniform_triangles = u.mesh.triangles.size();
        state.ResumeTiming();
        t0 = std::chrono::steady_clock::now();
        {
            const SimplifyMeshResult r = simplify_mesh(
                view, u.mesh,
                {.isovalue = in->isovalue, .tolerance = tol, .close_boundary = true});
            triangles = r.mesh.triangles.size();
            collapses = r.stats.collapses;
            benchmark::DoNotOptimize(r.mesh.triangles.data());
        }
        own += seconds_since(t0);
    }
    state.SetItemsProcessed(state.iterations() * bench::cell_count(view));
    state.SetLabel(in->name);
    state.counters["triangles"] = double(triangles);
    state.counters["triangle_ratio"] = double(triangles) / double(uniform_triangles);
    state.counters["ratio_to_uniform"] = own / reference;
    state.counters["uniform_ms"] = reference * 1e3 / double(state.iterations());
    state.counters["collapses"] = double(collapses);
}

void simplify_args(benchmark::internal::Benchmark* b) {
    for (const int shape : {bench::Nut, bench::Brainsmall}) b->Args({shape, 0, 50});
    b->Args({bench::Sphere, 128, 50});
    b->Args({bench::Gyroid, 64, 50});
}

BENCHMARK(BM_Simplify)
    ->Name("Simplify/mesh")
    ->ArgNames({"shape", "res", "tol_percent"})
    ->Apply(simplify_args)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace isoray
