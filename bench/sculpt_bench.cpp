// The sculpt example's costs (docs/sculpt.md) on its default world (8 × 8 ×
// 4 chunks of 32³ cells, 255 × 255 × 127 samples), against remeshing the
// whole world in the same run.
//
// `Sculpt/edit/MODE/threads`: 200 radius-8 sphere subtracts (blend 1) along
// a trench that follows the ground across chunk borders, on one world
// built before the timer; edit-to-mesh milliseconds (samples written and
// the chunks remeshed) p50 / p95 / max, chunks remeshed per edit; and
// `whole_ms`, the whole world meshed afresh from the same samples after
// the edits (a new ChunkedMesher), with `p95_to_whole` = edit p95 / whole.
// MODE 0: adaptive with the player walking along (chunks within 64
// voxels exact; the player moves every 10 edits, those level-of-detail
// changes timed apart: `move_p50_ms`, `move_max_ms`); 1: adaptive at 0.5
// voxels everywhere, no player; 2: uniform exact chunks.
// `Sculpt/chunk/MODE`: one chunk remeshed alone at one thread: a radius-2
// sphere subtract at the centre of each chunk the ground crosses, which
// the mesher remeshes alone (the edit's samples reach no other chunk):
// p50 / p95 / max milliseconds of the mesher's update.
// Counters `bytes_per_chunk`: the world's samples, its chunks' meshes and
// the mesher's kept work, over its chunks (after the edits).
//
// Run with --benchmark_filter=Sculpt; the first iteration of each is a
// fresh world (first touches of its memory), later ones reuse nothing but
// the process: compare the two with --benchmark_repetitions.

#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <vector>

#include "octree/parallel.h"
#include "progress.h"
#include "sculpt_world.h"

namespace {

using Clock = std::chrono::steady_clock;

sculpt::WorldParams params(int mode) {
    sculpt::WorldParams p;
    p.adaptive = mode != 2;
    return p;
}

// The highest sample z inside the solid at column (x, y).
double ground_z(const sculpt::SculptWorld& w, int x, int y) {
    for (int z = w.geometry().dims.z() - 1; z >= 0; --z)
        if (w.volume().view().value(x, y, z) > 0) return z;
    return 0;
}

void percentiles(benchmark::State& state, std::vector<double> values, const char* prefix) {
    const examples::Percentiles p = examples::percentiles(std::move(values));
    state.counters[std::string(prefix) + "p50_ms"] = p.p50;
    state.counters[std::string(prefix) + "p95_ms"] = p.p95;
    state.counters[std::string(prefix) + "max_ms"] = p.max;
}

std::size_t world_bytes(const sculpt::SculptWorld& w) {
    std::size_t bytes = w.volume().bytes().size() + w.mesher().stats().fine_bytes;
    for (std::size_t b = 0; b < w.mesher().brick_count(); ++b) {
        const auto& m = w.mesher().brick_mesh(b);
        bytes += m.mesh.points_world.size() * sizeof(Eigen::Vector3d) +
                 m.mesh.triangles.size() * 12 + m.mesh.quads.size() * 16 +
                 m.vertex_key.size() * 8;
    }
    return bytes;
}

void BM_Edit(benchmark::State& state) {
    const int mode = int(state.range(0));
    const isoray::ThreadLimit limit(int(state.range(1)));
    std::vector<double> ms, moves;
    double remeshed = 0, whole = 0, bytes = 0;
    for (auto _ : state) {
        state.PauseTiming();
        sculpt::SculptWorld w(params(mode));
        std::vector<sculpt::Brush> edits;
        for (int i = 0; i < 200; ++i) {
            const double x = 20 + i * 1.08, y = 96 + 6 * std::sin(i / 22.0);
            sculpt::Brush b;
            b.mode = sculpt::Mode::Subtract;
            b.centre = {x, y, ground_z(w, int(x), int(y))};
            b.radius = 8;
            b.blend = 1;
            edits.push_back(b);
        }
        state.ResumeTiming();
        for (std::size_t i = 0; i < edits.size(); ++i) {
            if (mode == 0 && i % 10 == 0) {
                const sculpt::Brush& c = edits[std::min(i + 5, edits.size() - 1)];
                moves.push_back(w.move_player(c.centre + Eigen::Vector3d(0, 0, 2)).ms);
            }
            const sculpt::EditReport r = w.edit(edits[i]);
            ms.push_back(r.ms);
            remeshed += double(r.remeshed);
        }
        state.PauseTiming();
        const auto t0 = Clock::now();
        const isoray::ChunkedMesher fresh(w.source(), w.mesher_params());
        whole += examples::ms_since(t0);
        bytes = double(world_bytes(w)) / double(w.mesher().brick_count());
        state.ResumeTiming();
    }
    percentiles(state, ms, "edit_");
    state.counters["remeshed_per_edit"] = remeshed / double(ms.size());
    state.counters["whole_ms"] = whole / double(state.iterations());
    state.counters["p95_to_whole"] =
        examples::percentiles(ms).p95 / (whole / double(state.iterations()));
    if (!moves.empty()) {
        const examples::Percentiles m = examples::percentiles(moves);
        state.counters["move_p50_ms"] = m.p50;
        state.counters["move_max_ms"] = m.max;
    }
    state.counters["bytes_per_chunk"] = bytes;
}

void BM_Chunk(benchmark::State& state) {
    const int mode = int(state.range(0));
    const isoray::ThreadLimit limit(1);
    std::vector<double> ms;
    for (auto _ : state) {
        state.PauseTiming();
        sculpt::SculptWorld w(params(mode));
        if (mode == 0) w.move_player(Eigen::Vector3d(127, 127, 40));
        state.ResumeTiming();
        for (std::size_t b = 0; b < w.mesher().brick_count(); ++b) {
            if (w.mesher().brick_mesh(b).mesh.face_count() == 0) continue;
            const isoray::CellBox& box = w.mesher().brick_box(b);
            const Eigen::Vector3i c = (box.lo + box.hi) / 2;
            const double z = ground_z(w, c.x(), c.y());
            if (z < box.lo.z() + 8 || z > box.hi.z() - 8) continue;
            sculpt::Brush e;
            e.mode = sculpt::Mode::Subtract;
            e.centre = {double(c.x()), double(c.y()), z};
            e.radius = 2;
            const sculpt::EditReport r = w.edit(e);
            if (r.remeshed == 1) ms.push_back(r.mesh_ms);
        }
    }
    percentiles(state, ms, "chunk_");
    state.counters["chunks"] = double(ms.size()) / double(state.iterations());
}

}  // namespace

BENCHMARK(BM_Edit)
    ->Name("Sculpt/edit")
    ->ArgsProduct({{0, 1, 2}, {1, 2}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);
BENCHMARK(BM_Chunk)->Name("Sculpt/chunk")->DenseRange(0, 2)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK_MAIN();
