// sculpt: a destructible voxel world in chunks. Applies an edit script
// (dig, build, blast, smooth) brush by brush; after each edit the engine
// remeshes only the chunks it reaches. Writes per-edit statistics and
// latency as JSON and a PNG plot, the final world as .glb (one node per
// chunk) and a picture of it. `sculpt` alone runs the shipped script.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/quality/plot_report.h"
#include "engine/region/mesh_region.h"
#include "octree/parallel.h"
#include "cli_main.h"
#include "progress.h"
#include "render.h"
#include "script.h"
#include "sculpt_world.h"

namespace fs = std::filesystem;

namespace {

struct Options {
    std::string script;
    std::string out = "sculpt-out";
    std::vector<int> chunks = {8, 8, 4};
    int brick = 32;
    double tolerance = sculpt::WorldParams{}.tolerance;
    bool uniform = false;
    double near = sculpt::WorldParams{}.near;
    double keep_mib = double(sculpt::WorldParams{}.kept_bytes >> 20);
    int threads = 0;
};

fs::path default_script() {
    const fs::path here = fs::path(SCULPT_DATA_DIR) / "sculpt" / "demo.txt";
    if (fs::exists(here)) return here;
    return fs::path(SCULPT_INSTALLED_DATA_DIR) / "sculpt" / "demo.txt";
}

int run(const Options& o) {
    if (o.chunks.size() != 3) throw isoray::UsageError("--chunks takes three counts X Y Z");
    if (o.threads < 0) throw isoray::UsageError("--threads must be >= 0");
    if (!(o.keep_mib >= 0 && o.keep_mib <= 1 << 20))
        throw isoray::UsageError("--keep-mib must be 0 to 1048576");
    const isoray::ThreadLimit limit(o.threads);
    sculpt::WorldParams wp;
    wp.chunks = Eigen::Vector3i(o.chunks[0], o.chunks[1], o.chunks[2]);
    wp.brick = o.brick;
    wp.adaptive = !o.uniform;
    wp.tolerance = o.tolerance;
    wp.near = o.near;
    wp.kept_bytes = std::size_t(o.keep_mib * double(1 << 20));
    // Everything that can be refused is, before any work.
    const fs::path script = o.script.empty() ? default_script() : fs::path(o.script);
    const std::vector<sculpt::ScriptEdit> edits = sculpt::read_script(script, wp.truncation);
    if (std::none_of(edits.begin(), edits.end(), [](const auto& e) { return !e.player; }))
        throw isoray::UsageError(script.string() + ": no edits");

    examples::Progress progress("sculpt");
    progress.show("meshing the world", 0, edits.size());
    sculpt::SculptWorld world(wp);
    std::size_t clipped = 0;
    for (const sculpt::ScriptEdit& e : edits)
        if (!e.player && !world.reaches_world(e.brush))
            throw isoray::UsageError(script.string() + ":" + std::to_string(e.line) +
                                     ": the brush lies outside the world's box");
    const auto& g = world.geometry();
    std::cout << "world:      " << g.dims.x() << " x " << g.dims.y() << " x " << g.dims.z()
              << " samples, " << world.mesher().brick_count() << " chunks of " << o.brick
              << "^3 cells, "
              << (o.uniform ? std::string("uniform exact")
                            : "adaptive, tolerance " + std::to_string(o.tolerance) + " voxels")
              << "\n"
              << "first mesh: " << world.triangles() << " triangles in " << world.initial_ms()
              << " ms\n";

    std::vector<char> edited(world.mesher().brick_count(), 0);
    nlohmann::json steps = nlohmann::json::array(), move_steps = nlohmann::json::array();
    std::vector<double> ms, remeshed, x, move_ms;
    std::size_t moves = 0;
    for (std::size_t s = 0; s < edits.size(); ++s) {
        progress.show("editing", s, edits.size());
        if (edits[s].player) {
            const Eigen::Vector3d& p = edits[s].at;
            const sculpt::MoveReport m = world.move_player(p);
            ++moves;
            move_ms.push_back(m.ms);
            move_steps.push_back({{"step", s},
                             {"line", edits[s].line},
                             {"player", {p.x(), p.y(), p.z()}},
                             {"ms", m.ms},
                             {"chunks_decided", m.decided},
                             {"chunks_remeshed", m.remeshed},
                             {"triangles", m.triangles}});
            continue;
        }
        const sculpt::Brush& b = edits[s].brush;
        const sculpt::EditReport r = world.edit(b);
        clipped += r.clipped;
        ms.push_back(r.ms);
        remeshed.push_back(double(r.remeshed));
        x.push_back(double(ms.size() - 1));
        steps.push_back({{"step", s},
                         {"line", edits[s].line},
                         {"mode", sculpt::name(b.mode)},
                         {"shape", sculpt::name(b.shape)},
                         {"centre", {b.centre.x(), b.centre.y(), b.centre.z()}},
                         {"ms", r.ms},
                         {"field_ms", r.field_ms},
                         {"mesh_ms", r.mesh_ms},
                         {"samples_changed", r.samples},
                         {"clipped", r.clipped},
                         {"chunks_remeshed", r.remeshed},
                         {"chunks_changed", r.changed_chunks},
                         {"triangles", r.triangles}});
        for (const std::size_t c : r.remeshed_chunks) edited[c] = 1;
    }
    progress.show("checking against a fresh mesh", edits.size(), edits.size());
    // The same field meshed afresh: the whole-world cost the local remeshing
    // saves, and a check that it gave the same mesh.
    const auto t0 = std::chrono::steady_clock::now();
    const isoray::ChunkedMesher fresh(world.source(), world.mesher_params());
    const double fresh_ms = examples::ms_since(t0);
    const isoray::IndexedMesh joined = world.mesher().stitched().mesh;
    const bool same = fresh.stitched().mesh == joined;
    if (!same)
        throw std::logic_error("the edited world's mesh differs from the field meshed afresh");

    progress.show("writing", edits.size(), edits.size());
    const examples::Percentiles p = examples::percentiles(ms);
    const examples::Percentiles pr = examples::percentiles(remeshed);
    const examples::Percentiles pm = examples::percentiles(move_ms);
    const nlohmann::json report = {
        {"script", script.string()},
        {"world", {{"samples", {g.dims.x(), g.dims.y(), g.dims.z()}},
                   {"chunks", {wp.chunks.x(), wp.chunks.y(), wp.chunks.z()}},
                   {"brick_cells", wp.brick},
                   {"adaptive", wp.adaptive},
                   {"tolerance_voxels", wp.adaptive ? wp.tolerance : 0.0},
                   {"truncation_voxels", wp.truncation},
                   {"near_voxels", wp.near}}},
        {"threads", isoray::available_threads()},
        {"first_mesh_ms", world.initial_ms()},
        {"whole_world_remesh_ms", fresh_ms},
        {"equals_fresh_mesh", same},
        {"edits", steps},
        {"edit_ms", {{"p50", p.p50}, {"p95", p.p95}, {"max", p.max}}},
        {"chunks_remeshed", {{"p50", pr.p50}, {"p95", pr.p95}, {"max", pr.max}}},
        {"clipped_edits", clipped},
        {"player_moves", move_steps},
        {"player_move_ms", {{"p50", pm.p50}, {"p95", pm.p95}, {"max", pm.max}}},
        {"triangles", world.triangles()},
        {"vertices", joined.points_world.size()}};

    fs::create_directories(o.out);
    world.write_glb(fs::path(o.out) / "world.glb");
    examples::write_text(fs::path(o.out) / "edits.json", report.dump(2) + "\n");
    isoray::PlotSpec plot;
    plot.title = "Edits: edit-to-mesh time and chunks remeshed";
    plot.x_label = "edit";
    plot.y_label = "ms / chunks";
    plot.series = {{"ms", x, ms, true, false}, {"chunks remeshed", x, remeshed, true, false}};
    isoray::write_plot_png(plot, fs::path(o.out) / "latency.png");
    sculpt::render_png(world, edited, fs::path(o.out) / "world.png");

    std::cout << "edits:      " << ms.size() << " at " << isoray::available_threads()
              << " threads: edit-to-mesh ms p50 " << p.p50 << ", p95 " << p.p95 << ", max "
              << p.max << "; chunks remeshed p50 " << pr.p50 << ", max " << pr.max << "\n";
    if (moves)
        std::cout << "player:     " << moves << " moves, level of detail changed in ms p50 "
                  << pm.p50 << ", max " << pm.max << " (chunks within " << wp.near
                  << " voxels exact)\n";
    if (clipped) std::cout << "clipped:    " << clipped << " edits reached past the world's box\n";
    std::cout << "whole world remeshed: " << fresh_ms << " ms (the same mesh: "
              << world.triangles() << " triangles)\n"
              << "output:     " << (fs::path(o.out) / "world.glb").string()
              << ", world.png, edits.json, latency.png\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"sculpt: a destructible voxel world in chunks, edited by a script of brushes"};
    Options o;
    app.add_option("--script", o.script,
                   "edit script (docs/sculpt.md; default: the shipped demo script)");
    app.add_option("--out", o.out, "output folder")->capture_default_str();
    app.add_option("--chunks", o.chunks, "chunks per axis X Y Z")->expected(3)
        ->capture_default_str();
    app.add_option("--brick", o.brick, "cells per chunk side")->capture_default_str();
    app.add_option("--tolerance", o.tolerance, "voxels, the adaptive chunks' tolerance")
        ->capture_default_str();
    app.add_flag("--uniform", o.uniform, "uniform exact chunks instead of adaptive");
    app.add_option("--near", o.near,
                   "voxels: chunks this near the player are exact (0: none; the script's "
                   "player lines move it)")
        ->capture_default_str();
    app.add_option("--keep-mib", o.keep_mib,
                   "MiB the engine keeps of the chunks' work between edits")
        ->capture_default_str();
    app.add_option("--threads", o.threads, "worker threads (0 = all)")->capture_default_str();
    return examples::cli_main("sculpt", app, argc, argv, [&] { return run(o); });
}
