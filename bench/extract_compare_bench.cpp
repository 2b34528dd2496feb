// Extraction on the same inputs: Marching Cubes (the uniform baseline) and
// uniform dual contouring with either vertex placement, at 1 and 2 threads.
//
// Benchmarks `Extract/mc`, `Extract/dual_projected` (the default, embedded
// mesh, as all dual rows but the plain references below),
// `Extract/dual_diagonal` and `Extract/dual_workspace` (projected, with a
// DualContourWorkspace whose result is recycled every iteration, as a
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
// interleaves a plain dual_contour call (projected) the same way instead:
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
#include <string>
#include <utility>

#include "engine/baselines/marching_cubes.h"
#include "engine/uniform/dual_contour.h"
#include "bench/bench_inputs.h"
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


enum class Method {
    Mc,
    DualProjected,
    DualDiagonal,
    DualWorkspace,
    DualEmbedded,
    DualEmbeddedWarm
};

bool is_embedded_comparison(Method m) {
    return m == Method::DualEmbedded || m == Method::DualEmbeddedWarm;
}

void BM_Extract(benchmark::State& state, Method method) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int threads = int(state.range(2));
    const Input* in = input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    const ThreadLimit limit(threads);
    const DualContourParams dual{
        .isovalue = in->isovalue,
        .placement = method == Method::DualDiagonal ? PlacementMode::Diagonal
                                                    : PlacementMode::Projected,
        .faces = FaceKind::Triangles,
        .close_boundary = false,
        .policy = ExecutionPolicy::Parallel};
    // The plain dual mesh (faces may cross), the embedded rows' reference.
    DualContourParams plain = dual;
    plain.embedded = false;
    const MarchingCubesParams mc{.isovalue = in->isovalue};
    std::size_t triangles = 0, vertices = 0;
    double own_seconds = 0.0, ref_seconds = 0.0;
    long own_faults = 0, ref_faults = 0;
    // Steady state of a caller extracting again and again: the workspace
    // has served one call already (a 256³ input runs one iteration per
    // repetition, which would otherwise time the first, cold call).
    DualContourWorkspace workspace, plain_workspace;
    if (method == Method::DualWorkspace || method == Method::DualEmbeddedWarm)
        workspace.recycle(dual_contour(view, dual, workspace));
    if (method == Method::DualEmbeddedWarm)
        plain_workspace.recycle(dual_contour(view, plain, plain_workspace));
    for (auto _ : state) {
        if (method != Method::Mc) {
            // The reference run (MC, or the plain dual call for the
            // workspace), outside the benchmark's timer.
            state.PauseTiming();
            const long f0 = minor_page_faults();
            const auto t0 = std::chrono::steady_clock::now();
            if (method == Method::DualEmbeddedWarm) {
                DualContourResult r = dual_contour(view, plain, plain_workspace);
                benchmark::DoNotOptimize(r.mesh.triangles.data());
                benchmark::ClobberMemory();
                plain_workspace.recycle(std::move(r));
            } else {
                const IndexedMesh mesh =
                    method == Method::DualWorkspace ? dual_contour(view, dual).mesh
                    : method == Method::DualEmbedded
                        ? dual_contour(view, plain).mesh
                        : marching_cubes(view, mc).mesh;
                benchmark::DoNotOptimize(mesh.triangles.data());
                benchmark::ClobberMemory();
            }
            ref_seconds += seconds_since(t0);
            ref_faults += minor_page_faults() - f0;
            state.ResumeTiming();
        }
        const long f0 = minor_page_faults();
        const auto t0 = std::chrono::steady_clock::now();
        if (method == Method::DualWorkspace ||
            method == Method::DualEmbeddedWarm) {
            DualContourResult r = dual_contour(view, dual, workspace);
            triangles = r.mesh.triangles.size();
            vertices = r.mesh.points_world.size();
            benchmark::DoNotOptimize(r.mesh.triangles.data());
            benchmark::ClobberMemory();
            workspace.recycle(std::move(r));
        } else {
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
        const std::string ref =
            method == Method::DualWorkspace || is_embedded_comparison(method)
                ? "plain"
                : "mc";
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
    const std::pair<const char*, Method> methods[] = {
        {"Extract/mc", Method::Mc},
        {"Extract/dual_projected", Method::DualProjected},
        {"Extract/dual_diagonal", Method::DualDiagonal},
        {"Extract/dual_workspace", Method::DualWorkspace},
        {"Extract/dual_embedded", Method::DualEmbedded},
        {"Extract/dual_embedded_warm", Method::DualEmbeddedWarm}};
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
