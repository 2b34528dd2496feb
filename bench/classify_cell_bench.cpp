// Classification + point placement throughput, in cells per second, on
// random cells (all sign cases) and on the active cells of a real CT volume.
#include <benchmark/benchmark.h>

#include <fstream>
#include <random>
#include <vector>

#include "engine/cell/classify_cell.h"
#include "engine/cell/place_points.h"
#include "engine/cell/solve_cubic.h"

namespace isoray {
namespace {

std::vector<CellCorners> random_cells(std::size_t n) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> d(-1.0, 1.0);
    std::vector<CellCorners> cells(n);
    for (auto& c : cells)
        for (double& x : c.value) x = d(rng);
    return cells;
}

// brainsmall: 128 × 128 × 84 uint8, x fastest (raw file read directly, so
// this benchmark does not depend on the NRRD reader). Active cells at iso
// 30.5 only.
const std::vector<CellCorners>& brain_cells() {
    static const std::vector<CellCorners> cells = [] {
        std::vector<CellCorners> out;
        std::ifstream in(ISORAY_SHARED_DATA_DIR "/brainsmall.raw", std::ios::binary);
        const int nx = 128, ny = 128, nz = 84;
        std::vector<unsigned char> v(std::size_t(nx) * ny * nz);
        if (!in.read(reinterpret_cast<char*>(v.data()), std::streamsize(v.size())))
            return out;
        const auto at = [&](int i, int j, int k) {
            return double(v[(std::size_t(k) * ny + j) * nx + i]);
        };
        for (int k = 0; k + 1 < nz; ++k)
            for (int j = 0; j + 1 < ny; ++j)
                for (int i = 0; i + 1 < nx; ++i) {
                    CellCorners c;
                    c.isovalue = 30.5;
                    int positive = 0;
                    for (int q = 0; q < 8; ++q) {
                        const auto& o = cube::kCornerOffset[q];
                        c.value[q] = at(i + o[0], j + o[1], k + o[2]);
                        positive += c.value[q] >= c.isovalue;
                    }
                    if (positive > 0 && positive < 8) out.push_back(c);
                }
        return out;
    }();
    return cells;
}

template <class Work>
void run_cells(benchmark::State& state, const std::vector<CellCorners>& cells, Work work) {
    if (cells.empty()) {
        state.SkipWithError("no cells (missing data file?)");
        return;
    }
    std::size_t i = 0;
    for (auto _ : state) {
        benchmark::DoNotOptimize(work(cells[i]));
        if (++i == cells.size()) i = 0;
    }
    state.SetItemsProcessed(state.iterations());
    state.counters["cells"] = double(cells.size());
}

void BM_ClassifyRandom(benchmark::State& state) {
    static const auto cells = random_cells(1 << 16);
    run_cells(state, cells, [](const CellCorners& c) { return classify_cell(c).configuration; });
}

void BM_ClassifyPlaceRandom(benchmark::State& state) {
    static const auto cells = random_cells(1 << 16);
    const auto mode = PlacementMode(state.range(0));
    run_cells(state, cells, [mode](const CellCorners& c) {
        const CellTopology t = classify_cell(c);
        return place_cell_points(c, t, {.mode = mode}).count;
    });
}

void BM_ClassifyPlaceBrain(benchmark::State& state) {
    const auto mode = PlacementMode(state.range(0));
    run_cells(state, brain_cells(), [mode](const CellCorners& c) {
        const CellTopology t = classify_cell(c);
        return place_cell_points(c, t, {.mode = mode}).count;
    });
}

void BM_SolveDiagonalCubic(benchmark::State& state) {
    static const auto cells = random_cells(1 << 16);
    const auto method = CubicMethod(state.range(0));
    run_cells(state, cells, [method](const CellCorners& c) {
        const CellValues t = relative_values(c);
        int n = 0;
        for (int d = 0; d < 4; ++d) n += solve_cubic(diagonal_cubic(t, d), {.method = method}).count;
        return n;
    });
}

BENCHMARK(BM_ClassifyRandom);
BENCHMARK(BM_ClassifyPlaceRandom)->Arg(0)->Arg(1)->ArgName("projected");
BENCHMARK(BM_ClassifyPlaceBrain)->Arg(0)->Arg(1)->ArgName("projected");
BENCHMARK(BM_SolveDiagonalCubic)->Arg(0)->Arg(1)->ArgName("nickalls");

}  // namespace
}  // namespace isoray
