// Marching Cubes throughput (samples per second) on analytic and real
// volumes, with the TBB worker count as an argument.
//
// Every iteration allocates its output afresh, as a one-shot extraction
// does, so the first-touch page faults of the output (taken in the serial
// std::vector::resize) are part of the time; the `page_faults` counter shows
// how many per iteration. On a VM they can be half of the time. To measure
// the sweep alone, keep freed memory in the heap by setting the glibc
// tunables glibc.malloc.mmap_threshold and glibc.malloc.trim_threshold to
// 4294967295 (GLIBC_TUNABLES=name=value:name=value); outputs above 32 MiB
// are still mmapped, since glibc caps the mmap threshold there.

#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdint>
#include <exception>
#include <map>
#include <string>
#include <utility>

#include "engine/baselines/marching_cubes.h"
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

// Args: shape (Shape), res (samples per axis; ignored for brainsmall),
// threads (TBB worker limit).
void BM_MarchingCubes(benchmark::State& state) {
    const int shape = int(state.range(0));
    const int res = int(state.range(1));
    const int threads = int(state.range(2));
    const Input* in = input_or_skip(state, shape, res);
    if (!in) return;
    const VolumeView view = in->volume.view();
    const MarchingCubesParams params{.isovalue = in->isovalue};
    const ThreadLimit limit(threads);
    MarchingCubesStats stats;
    const long faults_before = minor_page_faults();
    for (auto _ : state) {
        MarchingCubesResult r = marching_cubes(view, params);
        stats = r.stats;
        benchmark::DoNotOptimize(r.mesh.triangles.data());
        benchmark::ClobberMemory();
    }
    const long faults = minor_page_faults() - faults_before;
    const auto samples = static_cast<std::int64_t>(view.sample_count());
    state.SetItemsProcessed(state.iterations() * samples);
    state.SetLabel(in->name);
    state.counters["voxels"] = double(samples);
    state.counters["triangles"] = double(stats.triangles);
    state.counters["vertices"] = double(stats.vertices);
    state.counters["active_cells"] = double(stats.active_cells);
    state.counters["threads"] = threads;
    state.counters["page_faults"] =
        benchmark::Counter(double(faults), benchmark::Counter::kAvgIterations);
}

// Thread counts vary fastest, so that the 1- and 2-thread runs of one input
// are adjacent in the report.
void marching_cubes_args(benchmark::internal::Benchmark* b) {
    for (int shape : {Sphere, Gyroid})
        for (int res : {128, 256})
            for (int threads : {1, 2}) b->Args({shape, res, threads});
    for (int threads : {1, 2}) b->Args({Brainsmall, 0, threads});
}

BENCHMARK(BM_MarchingCubes)
    ->ArgNames({"shape", "res", "threads"})
    ->Apply(marching_cubes_args)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace isoray
