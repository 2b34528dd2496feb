// Octree build (stage 1a, octree::subdivide) throughput in cells per second,
// for a uniform split and two adaptive predicates, at 1 and 2 threads.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "octree/parallel.h"
#include "octree/split_predicates.h"
#include "octree/subdivide.h"

namespace {

using isoray::ExecutionPolicy;
using isoray::ThreadLimit;
namespace oc = isoray::octree;

// Squared distance, in finest cells, from point p to the box of `key`.
double distance2_to_cell(const oc::CellKey& key, int depth,
                         const std::array<double, 3>& p) {
    const oc::IndexBox b = oc::box_finest(key, depth);
    double d2 = 0;
    for (int a = 0; a < 3; ++a) {
        const double lo = b.min[a], hi = b.max[a];
        const double gap = std::max({lo - p[a], 0.0, p[a] - hi});
        d2 += gap * gap;
    }
    return d2;
}

// Graded refinement around a point: a cell splits while the point is within
// two cell sizes of it, so each level adds a shell of ~(5³ − 1) cells.
struct NearPoint {
    std::array<double, 3> p_finest;
    int depth;
    bool operator()(const oc::CellKey& key) const {
        const double s = oc::size_finest(key, depth);
        return distance2_to_cell(key, depth, p_finest) <= 4 * s * s;
    }
};

// Surface-like refinement: a cell splits while it may cross the sphere of
// radius r around c (|‖centre − c‖ − r| ≤ half diagonal).
struct CrossesSphere {
    std::array<double, 3> c_finest;
    double r_finest;
    int depth;
    bool operator()(const oc::CellKey& key) const {
        const double s = oc::size_finest(key, depth);
        const oc::IndexXyz m = oc::min_corner_finest(key, depth);
        double d2 = 0;
        for (int a = 0; a < 3; ++a) {
            const double q = m[a] + 0.5 * s - c_finest[a];
            d2 += q * q;
        }
        return std::abs(std::sqrt(d2) - r_finest) <= 0.87 * s;
    }
};

void report(benchmark::State& state, const oc::SubdivideResult& r) {
    state.counters["leaves"] = static_cast<double>(r.stats.leaf_count);
    state.counters["cells/s"] =
        benchmark::Counter(static_cast<double>(r.stats.cells_visited) *
                               static_cast<double>(state.iterations()),
                           benchmark::Counter::kIsRate);
    state.SetItemsProcessed(static_cast<std::int64_t>(r.stats.cells_visited) *
                            state.iterations());
}

void run(benchmark::State& state, const oc::IndexXyz& dims,
         const oc::ShouldSplit& pred) {
    const ThreadLimit limit(static_cast<int>(state.range(0)));
    const ExecutionPolicy policy = state.range(0) == 1
                                       ? ExecutionPolicy::Sequential
                                       : ExecutionPolicy::Parallel;
    oc::SubdivideResult last =
        oc::subdivide({.dims_finest = {1, 1, 1}}, oc::MaxLevel{0});
    for (auto _ : state) {
        last = oc::subdivide({.dims_finest = dims, .policy = policy}, pred);
        benchmark::DoNotOptimize(last.tree.leaves().data());
    }
    report(state, last);
}

// 128³ split uniformly to depth 7: 2 097 152 leaves.
void BM_SubdivideUniformDepth7(benchmark::State& state) {
    run(state, {128, 128, 128}, oc::MaxLevel{7});
}

// 1024³ (depth 10), graded towards one off-centre point.
void BM_SubdivideNearPointDepth10(benchmark::State& state) {
    run(state, {1024, 1024, 1024}, NearPoint{{300.5, 517.25, 640.75}, 10});
}

// 256³ (depth 8), refined along a sphere of radius 100.
void BM_SubdivideSphereShellDepth8(benchmark::State& state) {
    run(state, {256, 256, 256}, CrossesSphere{{128.3, 127.6, 129.1}, 100, 8});
}

BENCHMARK(BM_SubdivideUniformDepth7)
    ->ArgNames({"threads"})
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SubdivideNearPointDepth10)
    ->ArgNames({"threads"})
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_SubdivideSphereShellDepth8)
    ->ArgNames({"threads"})
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
