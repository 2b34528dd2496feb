// Extraction on the same inputs, every row through isoray::extract (the call
// users make): Marching Cubes (the uniform baseline) and uniform dual
// contouring with either vertex placement, at 1 and 2 threads.
//
// Benchmarks `Extract/mc`, `Extract/dual_projected` (the default, embedded
// mesh, as all dual rows but the plain references below),
// `Extract/dual_diagonal` and `Extract/dual_workspace` (projected, with a
// ExtractWorkspace whose result is recycled every iteration, as a
// caller extracting again and again would), args (shape, res, threads):
// res is the samples per axis of a generator (ignored, 0, for the NRRD
// files), threads the TBB worker limit. Counters: cells per second
// (SetItemsProcessed, all (nx−1)(ny−1)(nz−1) cells), triangles, vertices,
// minor page faults per iteration, and for the dual benchmarks
// `ratio_to_mc` (`ratio_to_plain` for the workspace one).
//
// `Extract/dual_embedded` (the default, embedded mesh) interleaves the plain
// dual mesh (`embedded = false`, faces may cross) instead: `ratio_to_plain`
// is the cost of the guarantee; `Extract/dual_embedded_warm` does the same
// with a recycled workspace on each side (no first-touch page faults).
//
// `ratio_to_mc` = this benchmark's wall time / the wall time of Marching
// Cubes on the same input and thread count, **measured in the same run,
// interleaved**: every iteration of a dual benchmark first runs MC once
// outside the benchmark's timer (PauseTiming), and both runs are timed with
// steady_clock; the ratio is of the sums over the iterations, so both sides
// see the same load of a shared machine. `mc_ref_ms` is that MC time per
// iteration, `mc_ref_page_faults` its page faults. `Extract/dual_workspace`
// interleaves the same call without a workspace the same way instead:
// `ratio_to_plain`, `plain_ref_ms`, `plain_ref_page_faults`.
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
#include <optional>
#include <string>
#include <utility>

#include "bench/bench_inputs.h"
#include "engine/extract.h"
#include "octree/parallel.h"

namespace isoray {
namespace {

using bench::Brainsmall;
using bench::Gyroid;
using bench::Input;
using bench::Nut;
using bench::Sphere;
using bench::cell_count;
using bench::input_or_skip;
using bench::minor_page_faults;
using bench::seconds_since;


// One benchmark row: what it times and what it interleaves as reference
// (the same call path, isoray::extract, on both sides).
struct Case {
    ExtractParams own;
    std::optional<ExtractParams> reference;
    const char* reference_name = "";
    // Both sides with a recycled ExtractWorkspace (steady state of a caller
    // extracting again and again), or only the timed side.
    bool own_warm = false, reference_warm = false;
};

void BM_Extract(benchmark::State& state, Case c) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int threads = int(state.range(2));
    const Input* in = input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    c.own.isovalue = in->isovalue;
    c.own.threads = threads;
    if (c.reference) {
        c.reference->isovalue = in->isovalue;
        c.reference->threads = threads;
    }
    std::size_t triangles = 0, vertices = 0;
    double own_seconds = 0.0, ref_seconds = 0.0;
    long own_faults = 0, ref_faults = 0;
    // A warm workspace has served one call already (a 256³ input runs one
    // iteration per repetition, which would otherwise time the first, cold
    // call).
    ExtractWorkspace own_ws, ref_ws;
    if (c.own_warm) own_ws.recycle(extract(view, c.own, own_ws));
    if (c.reference_warm) ref_ws.recycle(extract(view, *c.reference, ref_ws));
    const auto run = [&](const ExtractParams& p, bool warm, ExtractWorkspace& ws) {
        ExtractResult r = warm ? extract(view, p, ws) : extract(view, p);
        benchmark::DoNotOptimize(r.mesh.triangles.data());
        benchmark::ClobberMemory();
        triangles = r.mesh.triangles.size();
        vertices = r.mesh.points_world.size();
        if (warm) ws.recycle(std::move(r));
    };
    for (auto _ : state) {
        if (c.reference) {
            // The reference run, outside the benchmark's timer.
            state.PauseTiming();
            const long f0 = minor_page_faults();
            const auto t0 = std::chrono::steady_clock::now();
            run(*c.reference, c.reference_warm, ref_ws);
            ref_seconds += seconds_since(t0);
            ref_faults += minor_page_faults() - f0;
            state.ResumeTiming();
        }
        const long f0 = minor_page_faults();
        const auto t0 = std::chrono::steady_clock::now();
        run(c.own, c.own_warm, own_ws);
        own_seconds += seconds_since(t0);
        own_faults += minor_page_faults() - f0;
    }
    const double iterations = double(state.iterations());
    state.SetItemsProcessed(state.iterations() * cell_count(view));
    state.SetLabel(in->name);
    state.counters["triangles"] = double(triangles);
    state.counters["vertices"] = double(vertices);
    state.counters["page_faults"] = double(own_faults) / iterations;
    if (c.reference) {
        const std::string ref = c.reference_name;
        state.counters["ratio_to_" + ref] = own_seconds / ref_seconds;
        state.counters[ref + "_ref_ms"] = ref_seconds / iterations * 1e3;
        state.counters[ref + "_ref_page_faults"] =
            double(ref_faults) / iterations;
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
    const ExtractParams mc{.method = Method::MarchingCubes};
    const ExtractParams dual{.method = Method::Dual};  // embedded, projected
    ExtractParams diagonal = dual;
    diagonal.placement = PlacementMode::Diagonal;
    ExtractParams plain = dual;
    plain.embedded = false;
    // name, timed side, reference (or none), warm timed / reference side
    const auto row = [](ExtractParams own, std::optional<ExtractParams> ref,
                        const char* ref_name, bool own_warm, bool ref_warm) {
        return Case{own, ref, ref_name, own_warm, ref_warm};
    };
    const std::pair<const char*, Case> methods[] = {
        {"Extract/mc", row(mc, std::nullopt, "", false, false)},
        {"Extract/dual_projected", row(dual, mc, "mc", false, false)},
        {"Extract/dual_diagonal", row(diagonal, mc, "mc", false, false)},
        {"Extract/dual_workspace", row(dual, dual, "plain", true, false)},
        {"Extract/dual_embedded", row(dual, plain, "plain", false, false)},
        {"Extract/dual_embedded_warm", row(dual, plain, "plain", true, true)}};
    for (const auto& [name, c] : methods)
        benchmark::RegisterBenchmark(name, BM_Extract, c)
            ->ArgNames({"shape", "res", "threads"})
            ->Apply(extract_args)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
}

const bool registered = (register_extract_benchmarks(), true);

}  // namespace
}  // namespace isoray
