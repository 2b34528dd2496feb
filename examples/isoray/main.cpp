// isoray — command-line front end over the isoray engine library.
//
//   isoray                         main job on the built-in default volume
//   isoray mesh --in SPEC --iso V --out FILE [...]
//   isoray info --in SPEC [...]
//   isoray cells --in SPEC --iso V [...]   configuration census
//   isoray score MESH [...] / isoray compare --in SPEC ... --report DIR
//
// Exit status: 0 success, 1 bad data or I/O failure, 2 usage error. Errors
// are one line on stderr; no partial output file is ever left behind.

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <thread>
#include <string>
#include <variant>
#include <vector>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/mesh/remove_small_components.h"
#include "engine/mesh/remove_small_handles.h"
#include "engine/mesh/simplify_mesh.h"
#include "engine/io/atomic_file.h"
#include "engine/baselines/marching_cubes.h"
#include "engine/cell/cell_census.h"
#include "engine/cell/configuration_table.h"
#include "engine/uniform/dual_contour.h"
#include "engine/exceptions.h"
#include "engine/extract.h"
#include "engine/io/read_volume.h"
#include "engine/volume/volume.h"
#include "engine/io/write_mesh.h"
#include "octree/parallel.h"
#include "input_options.h"
#include "progress.h"
#include "score_commands.h"
#include "mesh_options.h"
#include "stream_command.h"

namespace fs = std::filesystem;
using isoray::InvalidInput;
using isoray::IoError;
using isoray::UsageError;

using isoray::cli::InputOptions;
using isoray::cli::MeshOptions;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Stage progress on stderr, only when stderr is a terminal: a pipe or a log
// file stays clean for the tools that parse our stdout.
class Progress {
public:
    Progress() : enabled_(::isatty(STDERR_FILENO) == 1) {}
    void stage(const std::string& what) {
        if (!enabled_) return;
        std::fprintf(stderr, "\r\033[K[isoray %6.2fs] %s", seconds_since(t0_),
                     what.c_str());
        std::fflush(stderr);
        open_ = true;
    }
    void done() {
        if (enabled_ && open_) std::fprintf(stderr, "\r\033[K");
        open_ = false;
    }
    ~Progress() { done(); }

private:
    bool enabled_;
    bool open_ = false;
    Clock::time_point t0_ = Clock::now();
};

fs::path default_volume_path() {
    for (const fs::path& dir : {fs::path(ISORAY_DATA_DIR),
                                fs::path(ISORAY_INSTALLED_DATA_DIR)}) {
        const fs::path p = dir / "nut.nhdr";
        std::error_code ec;
        if (fs::is_regular_file(p, ec)) return p;
    }
    throw IoError("built-in default volume nut.nhdr not found in " +
                  std::string(ISORAY_DATA_DIR) + " or " +
                  std::string(ISORAY_INSTALLED_DATA_DIR));
}


std::string format_vec(const auto& v) {
    std::ostringstream s;
    s << v[0] << " " << v[1] << " " << v[2];
    return s.str();
}

double choose_isovalue(const MeshOptions& o, const isoray::LoadedVolume& in,
                       const isoray::ValueRange& range) {
    return isoray::cli::choose_isovalue(o.iso, in.suggested_isovalue, range);
}

isoray::PlacementMode parse_placement(const std::string& p) {
    if (p == "projected") return isoray::PlacementMode::Projected;
    if (p == "diagonal") return isoray::PlacementMode::Diagonal;
    throw UsageError("unknown --placement '" + p + "' (projected or diagonal)");
}

int run_mesh(const MeshOptions& o) {
    // Reject what cannot run before any work.
    if (o.adaptive && !(*o.adaptive >= 0 && std::isfinite(*o.adaptive)))
        throw UsageError("--adaptive needs a tolerance in voxels >= 0");
    if (o.adaptive && o.method != "dual")
        throw UsageError("--adaptive needs --method dual");
    if (o.brick != 0 && !o.adaptive && o.max_memory == 0)
        throw UsageError("--brick needs --adaptive or --max-memory");
    if (o.min_feature && !(*o.min_feature >= 0 && std::isfinite(*o.min_feature)))
        throw UsageError("--min-feature needs a size in voxels >= 0");
    if (o.simplify && !(*o.simplify >= 0 && std::isfinite(*o.simplify)))
        throw UsageError("--simplify needs a tolerance in voxels >= 0");
    if (o.simplify && (o.method != "dual" || o.adaptive || o.allow_crossings ||
                       o.faces == "quads"))
        throw UsageError("--simplify needs the exact embedded triangle mesh: --method dual "
                         "without --adaptive, --allow-crossings or --faces quads");
    if (o.brick != 0 && o.adaptive && (o.brick < 8 || (o.brick & (o.brick - 1)) != 0))
        throw UsageError("--brick needs a power of two >= 8 (cells per brick side)");
    if (o.method != "mc" && o.method != "dual")
        throw UsageError("unknown --method '" + o.method + "' (mc or dual)");
    const isoray::PlacementMode placement = parse_placement(o.placement);
    if (o.faces != "triangles" && o.faces != "quads")
        throw UsageError("unknown --faces '" + o.faces + "' (triangles or quads)");
    if (o.method == "mc" && (o.faces == "quads" || o.close_boundary))
        throw UsageError("--faces quads and --close-boundary need --method dual");
    if (o.allow_crossings && o.method != "dual")
        throw UsageError("--allow-crossings needs --method dual");
    if (o.threads < 0) throw UsageError("--threads must be >= 0");
    isoray::mesh_format_for(o.out);
    if (o.max_memory != 0) {
        if (o.method != "dual" || o.simplify || o.min_feature)
            throw UsageError("--max-memory meshes with --method dual, without --simplify "
                             "or --min-feature (they need the whole mesh in memory)");
        return isoray::cli::run_mesh_streamed(o);
    }

    isoray::ThreadLimit limit(o.threads);
    Progress progress;
    nlohmann::json stats;
    const auto t_read = Clock::now();
    progress.stage("reading " + o.input.spec);
    const isoray::LoadedVolume in = o.input.load();
    const isoray::VolumeView view = in.volume.view();
    const isoray::ValueRange range = isoray::value_range(view);
    const double iso = choose_isovalue(o, in, range);
    const double read_seconds = seconds_since(t_read);

    isoray::IndexedMesh mesh;
    std::size_t active_cells = 0;
    nlohmann::json method_stats;
    const std::string extracting = o.method == "mc" ? "extracting (marching cubes)"
                                   : o.brick        ? "extracting (adaptive octree dual "
                                                      "contouring by bricks)"
                                   : o.adaptive     ? "extracting (adaptive octree dual contouring)"
                                                    : "extracting (exact dual contouring)";
    progress.stage(extracting);
    int percent = -1;  // the last shown
    const auto t_extract = Clock::now();
    isoray::ExtractResult extracted = isoray::extract(
        view, {.isovalue = iso,
               .method = o.method == "mc" ? isoray::Method::MarchingCubes
                         : o.adaptive     ? isoray::Method::Adaptive
                                          : isoray::Method::Dual,
               .tolerance = o.adaptive.value_or(0.0),
               .placement = placement,
               .faces = o.faces == "quads" ? isoray::FaceKind::Quads
                                           : isoray::FaceKind::Triangles,
               .close_boundary = o.close_boundary,
               .embedded = !o.allow_crossings,
               .policy = isoray::ExecutionPolicy::Parallel,
               .brick = o.brick,
               .progress = [&](double done) {
                   if (int(100 * done) == percent) return;
                   percent = int(100 * done);
                   progress.stage(extracting + " " + std::to_string(percent) + "%");
               }});
    mesh = std::move(extracted.mesh);
    if (const auto* mc = std::get_if<isoray::MarchingCubesStats>(&extracted.stats.detail)) {
        active_cells = mc->active_cells;
    } else if (const auto* rs = std::get_if<isoray::MeshRegionStats>(&extracted.stats.detail)) {
        method_stats = {{"placement", o.placement},
                        {"embedded", !o.allow_crossings},
                        {"tolerance_voxels", *o.adaptive},
                        {"brick_cells", o.brick},
                        {"samples_read", rs->samples_read},
                        {"broken_leaves", rs->broken_leaves},
                        {"seconds",
                         {{"leaves", rs->seconds.leaves},
                          {"faces", rs->seconds.faces},
                          {"stitch", rs->seconds.stitch}}}};
    } else if (const auto* ac =
                   std::get_if<isoray::AdaptiveContourStats>(&extracted.stats.detail)) {
        active_cells = ac->fine.active_cells;
        const auto& s = *ac;
        method_stats = {{"placement", o.placement},
                        {"embedded", !o.allow_crossings},
                        {"tolerance_voxels", *o.adaptive},
                        {"uniform_triangles",
                         s.fine.triangles + 2 * s.fine.quads},
                        {"leaves", s.octree.leaves},
                        {"leaves_per_level", s.octree.leaves_per_level},
                        {"coarse_vertices", s.coarse_vertices},
                        {"vertex_fallbacks", s.vertex_fallbacks},
                        {"collapsed_faces", s.collapsed_faces},
                        {"pinched_faces", s.pinched_faces},
                        {"fold_rounds", s.rounds},
                        {"seconds",
                         {{"fine_mesh", s.seconds.fine_mesh},
                          {"build_octree", s.seconds.build_octree},
                          {"place", s.seconds.place},
                          {"connect", s.seconds.connect}}},
                        {"folded_leaves_split", s.refined_folds},
                        {"unembedded_leaves_split", s.refined_unembedded},
                        {"too_far_leaves_split", s.refined_too_far},
                        {"face_points", s.face_points},
                        {"chord_splits", s.chord_splits},
                        {"cone_refits", s.cone_refits},
                        {"split_because",
                         {{"complex_cells", s.octree.complex_cells},
                          {"outside_data", s.octree.outside_data},
                          {"edge_crossings", s.octree.edge_crossings},
                          {"face_crossings", s.octree.face_crossings},
                          {"not_disk", s.octree.not_disk},
                          {"not_flat", s.octree.not_flat},
                          {"folds_unembedded_or_too_far", s.octree.forced}}}};
    } else {
        const auto& s = std::get<isoray::DualContourStats>(extracted.stats.detail);
        active_cells = s.active_cells;
        method_stats = {{"placement", o.placement},
                        {"embedded", !o.allow_crossings},
                        {"edge_points", s.edge_points},
                        {"chord_diamonds", s.chord_diamonds},
                        {"tangled_pillows", s.tangled_pillows},
                        {"tangled_pillows_left", s.tangled_pillows_left},
                        {"cone_refits", s.cone_refits},
                        {"tunnel_cells", s.tunnel_cells},
                        {"split_components", s.split_components},
                        {"boundary_vertices", s.boundary_vertices},
                        {"fill_polygons", s.fill_polygons},
                        {"inner_triangles", s.inner_triangles},
                        {"tie_vertices", s.tie_vertices},
                        {"shallow_tie_vertices", s.shallow_tie_vertices},
                        {"zero_volume_components", s.zero_volume_components},
                        {"welded_vertices", s.welded_vertices},
                        {"attachment_fallbacks", s.attachment_fallbacks},
                        {"placement_fallbacks", s.placement_fallbacks},
                        {"active_blocks", s.active_blocks},
                        {"blocks", s.blocks},
                        {"seconds", {{"find_cells", s.seconds.find_cells},
                                     {"plan_cells", s.seconds.plan_cells},
                                     {"count_faces", s.seconds.count_faces},
                                     {"fill", s.seconds.fill},
                                     {"finish", s.seconds.finish}}}};
    }
    const double extract_seconds = seconds_since(t_extract);

    nlohmann::json min_feature_stats;
    if (o.min_feature) {
        isoray::RemoveSmallComponentsResult pruned = isoray::remove_small_components(
            view.geometry, mesh, {.min_size = *o.min_feature});
        const std::string searching = "removing small handles";
        progress.stage(searching);
        percent = -1;
        isoray::RemoveSmallHandlesResult cut = isoray::remove_small_handles(
            view.geometry, pruned.mesh,
            {.min_size = *o.min_feature, .progress = [&](double done) {
                 if (int(100 * done) == percent) return;
                 percent = int(100 * done);
                 progress.stage(searching + " " + std::to_string(percent) + "%");
             }});
        mesh = std::move(cut.mesh);
        const auto& h = cut.stats;
        min_feature_stats = {{"size_voxels", *o.min_feature},
                             {"components", pruned.stats.components},
                             {"removed_components", pruned.stats.removed_components},
                             {"removed_faces", pruned.stats.removed_faces},
                             {"handles", {{"genus", h.genus},
                                          {"removed", h.removed_handles},
                                          {"refused_cuts", h.refused_cuts},
                                          {"skipped_components", h.skipped_components},
                                          {"removed_faces", h.removed_faces},
                                          {"added_faces", h.added_faces},
                                          {"seconds", h.seconds}}}};
    }

    nlohmann::json simplify_stats;
    if (o.simplify) {
        const std::string simplifying = "simplifying";
        progress.stage(simplifying);
        percent = -1;
        const std::size_t uniform_triangles = mesh.triangles.size() + 2 * mesh.quads.size();
        isoray::SimplifyMeshResult simplified = isoray::simplify_mesh(
            view, mesh,
            {.isovalue = iso,
             .tolerance = *o.simplify,
             .close_boundary = o.close_boundary,
             .progress = [&](double done) {
                 if (int(100 * done) == percent) return;
                 percent = int(100 * done);
                 progress.stage(simplifying + " " + std::to_string(percent) + "%");
             }});
        mesh = std::move(simplified.mesh);
        const auto& s = simplified.stats;
        simplify_stats = {{"tolerance_voxels", *o.simplify},
                          {"uniform_triangles", uniform_triangles},
                          {"collapses", s.collapses},
                          {"placed_collapses", s.placed_collapses},
                          {"faces_split_off", s.faces_split_off},
                          {"refused",
                           {{"normal", s.refused_normal},
                            {"surface_to_mesh", s.refused_surface_to_mesh},
                            {"mesh_to_surface", s.refused_mesh_to_surface},
                            {"crossing", s.refused_crossing}}},
                          {"seconds", s.seconds}};
    }

    progress.stage("writing " + o.out);
    const auto t_write = Clock::now();
    isoray::write_mesh(mesh, o.out,
                       {.binary = !o.ascii,
                        .precision = o.single ? isoray::CoordinatePrecision::Float
                                              : isoray::CoordinatePrecision::Double});
    const double write_seconds = seconds_since(t_write);
    progress.done();

    const int threads =
        o.threads > 0 ? o.threads : int(std::thread::hardware_concurrency());
    std::cout << "input:      " << in.source << "  (" << format_vec(view.dims())
              << ", " << isoray::dtype_name(view.dtype) << ", range "
              << range.min << " .. " << range.max << ")\n"
              << "isovalue:   " << iso << "\n"
              << "method:     " << o.method
              << (o.method == "dual" ? " (" + o.placement + " placement)" : "")
              << "  (threads " << threads << ")\n";
    if (o.adaptive && o.brick)
        std::cout << "adaptive:   tolerance " << *o.adaptive << " voxels, by bricks of "
                  << o.brick << "^3 cells\n";
    else if (o.adaptive)
        std::cout << "adaptive:   tolerance " << *o.adaptive << " voxels, "
                  << method_stats["uniform_triangles"].get<std::size_t>()
                  << " triangles in the uniform mesh\n";
    if (o.min_feature)
        std::cout << "min-feature: removed "
                  << min_feature_stats["removed_components"].get<std::size_t>() << " of "
                  << min_feature_stats["components"].get<std::size_t>()
                  << " components and "
                  << min_feature_stats["handles"]["removed"].get<std::size_t>() << " of "
                  << min_feature_stats["handles"]["genus"].get<std::size_t>()
                  << " handles smaller than " << *o.min_feature << " voxels\n";
    if (o.simplify)
        std::cout << "simplified: tolerance " << *o.simplify << " voxels, "
                  << simplify_stats["uniform_triangles"].get<std::size_t>()
                  << " triangles in the uniform mesh, "
                  << simplify_stats["seconds"].get<double>() << " s\n";
    std::cout << "mesh:       " << mesh.points_world.size() << " vertices, "
              << mesh.triangles.size() << " triangles, " << mesh.quads.size()
              << " quads, " << active_cells << " active cells\n"
              << "output:     " << o.out << "\n"
              << "extract_seconds: " << extract_seconds << "\n";

    if (!o.stats_json.empty()) {
        stats["input"] = in.source;
        stats["dims"] = {view.dims().x(), view.dims().y(), view.dims().z()};
        stats["dtype"] = std::string(isoray::dtype_name(view.dtype));
        stats["isovalue"] = iso;
        stats["method"] = o.method;
        stats["threads"] = threads;
        stats["vertices"] = mesh.points_world.size();
        stats["triangles"] = mesh.triangles.size();
        stats["quads"] = mesh.quads.size();
        stats["active_cells"] = active_cells;
        if (!method_stats.is_null())
            stats[o.adaptive ? "adaptive" : "dual"] = method_stats;
        if (!simplify_stats.is_null()) stats["simplify"] = simplify_stats;
        if (!min_feature_stats.is_null()) stats["min_feature"] = min_feature_stats;
        stats["seconds"] = {{"read", read_seconds},
                            {"extract", extract_seconds},
                            {"write", write_seconds}};
        stats["extract_seconds"] = extract_seconds;
        stats["output"] = o.out;
        const std::string text = stats.dump(2) + "\n";
        examples::write_text(o.stats_json, text);
    }
    return 0;
}

struct CellsOptions {
    InputOptions input;
    std::optional<double> iso;
    std::string placement = "diagonal";
};

// The configuration census: how many cells of each of the 31 trilinear
// configurations a volume holds, tunnels, and points per cell.
int run_cells(const CellsOptions& o) {
    const isoray::PlacementMode placement = parse_placement(o.placement);
    const isoray::LoadedVolume in = o.input.load();
    const isoray::VolumeView view = in.volume.view();
    const isoray::ValueRange range = isoray::value_range(view);
    MeshOptions m;
    m.iso = o.iso;
    const double iso = choose_isovalue(m, in, range);
    const isoray::CensusResult c =
        isoray::cell_census(view, {.isovalue = iso, .mode = placement});
    std::cout << "input:        " << in.source << "  (" << format_vec(view.dims())
              << ")\n"
              << "isovalue:     " << iso << "\n"
              << "cells:        " << c.stats.cells << "  (active "
              << c.stats.active_cells << ")\n"
              << "tunnel cells: " << c.tunnel_cells << "\n"
              << "points:       " << c.stats.points << "  (" << o.placement
              << " placement)\n"
              << "configuration  cells\n";
    for (int i = 1; i < isoray::kConfigurationCount; ++i)
        std::printf("  %-12s %llu\n",
                    std::string(isoray::kConfigurations[std::size_t(i)].name).c_str(),
                    static_cast<unsigned long long>(c.per_configuration[std::size_t(i)]));
    std::cout << "points per active cell\n";
    for (std::size_t n = 0; n < c.points_per_cell.size(); ++n)
        if (c.points_per_cell[n] > 0)
            std::printf("  %2zu: %llu\n", n,
                        static_cast<unsigned long long>(c.points_per_cell[n]));
    return 0;
}

int run_info(const InputOptions& input) {
    const isoray::LoadedVolume in = input.load();
    const isoray::VolumeView v = in.volume.view();
    const isoray::ValueRange r = isoray::value_range(v);
    constexpr int kBins = 10;
    std::vector<std::size_t> hist(kBins, 0);
    std::size_t at_or_above = 0;
    double sum = 0.0;
    isoray::dispatch_dtype(v.dtype, [&](auto tag) {
        using T = decltype(tag);
        const double width = (r.max - r.min) / kBins;
        for (const T s : v.samples<T>()) {
            const double x = double(s);
            sum += x;
            int b = width > 0 ? int((x - r.min) / width) : 0;
            hist[std::size_t(std::min(b, kBins - 1))]++;
            if (in.suggested_isovalue && x >= *in.suggested_isovalue)
                ++at_or_above;
        }
    });
    const double n = double(v.sample_count());
    std::cout << "input:      " << in.source << "\n"
              << "dims:       " << format_vec(v.dims()) << "  ("
              << v.sample_count() << " samples)\n"
              << "dtype:      " << isoray::dtype_name(v.dtype) << "\n"
              << "spacing:    " << format_vec(v.geometry.spacing_world) << "\n"
              << "origin:     " << format_vec(v.geometry.origin_world) << "\n"
              << "range:      " << r.min << " .. " << r.max << "\n"
              << "mean:       " << sum / n << "\n";
    if (in.suggested_isovalue)
        std::cout << "suggested isovalue: " << *in.suggested_isovalue << "  ("
                  << 100.0 * double(at_or_above) / n << " % of samples >= it)\n";
    std::cout << "histogram (" << kBins << " bins, % of samples):\n";
    const double width = (r.max - r.min) / kBins;
    for (int b = 0; b < kBins; ++b) {
        std::printf("  [%12.6g, %12.6g%c %6.2f %%\n", r.min + b * width,
                    r.min + (b + 1) * width, b + 1 == kBins ? ']' : ')',
                    100.0 * double(hist[std::size_t(b)]) / n);
    }
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"isoray: exact isosurfaces from scalar volumes"};
    app.require_subcommand(0, 1);

    MeshOptions mesh;
    CLI::App* mesh_cmd = app.add_subcommand("mesh", "extract a mesh");
    mesh.input.add_to(mesh_cmd, true);
    mesh_cmd->add_option("--iso", mesh.iso,
                         "isovalue (default: the input's suggested one)");
    mesh_cmd->add_option("--out", mesh.out, "OUT.ply|.obj|.off|.stl")
        ->required();
    mesh_cmd->add_option("--method", mesh.method, "dual | mc")
        ->capture_default_str();
    mesh_cmd->add_option("--placement", mesh.placement,
                         "dual vertices: projected | diagonal")
        ->capture_default_str();
    mesh_cmd->add_option("--faces", mesh.faces, "triangles | quads")
        ->capture_default_str();
    mesh_cmd->add_flag("--close-boundary", mesh.close_boundary,
                       "close surfaces that leave the volume (pad with its "
                       "minimum)");
    mesh_cmd->add_flag("--allow-crossings", mesh.allow_crossings,
                       "the plain dual mesh (a quad around each cut edge, "
                       "about half the triangles) whose faces may cross; "
                       "default: every triangle in one cell or leaf, none "
                       "crossing");
    mesh_cmd->add_option("--adaptive", mesh.adaptive,
                         "adaptive octree mesh: largest distance to the "
                         "uniform surface, voxels (0 = uniform mesh)");
    mesh_cmd->add_option("--brick", mesh.brick,
                         "with --adaptive: mesh brick by brick, bricks of this many "
                         "cells per side (a power of two >= 8; leaves up to 8 cells), "
                         "holding one brick's fine mesh at a time per thread; with "
                         "--max-memory: the bricks read from disk (default 64, 32 "
                         "adaptive)");
    mesh_cmd->add_option("--max-memory", mesh.max_memory,
                         "mesh a raw or NRRD (raw encoding) file larger than memory: read "
                         "brick by brick from disk and write the PLY as it is made, the "
                         "process within SIZE bytes (suffixes K, M, G: powers of 1024)")
        ->transform(CLI::AsSizeValue(false));
    mesh_cmd->add_option("--simplify", mesh.simplify,
                         "collapse edges of the exact mesh while every surface point "
                         "and face stays within this many voxels of the exact surface "
                         "(vertices stay exact; topology kept)");
    mesh_cmd->add_option("--min-feature", mesh.min_feature,
                         "remove closed components whose bounding box is smaller than "
                         "this many voxels on every axis, and cut handles a loop shorter "
                         "than pi times this many voxels goes around (before --simplify)");
    mesh_cmd->add_option("--threads", mesh.threads, "worker threads (0 = all)");
    mesh_cmd->add_option("--stats-json", mesh.stats_json,
                         "write timings and counts as JSON");
    mesh_cmd->add_flag("--ascii", mesh.ascii, "text PLY/STL (OBJ and OFF are text)");
    mesh_cmd->add_flag("--float", mesh.single,
                       "single-precision coordinates (default double; STL is "
                       "always float32)");

    InputOptions info;
    CLI::App* info_cmd = app.add_subcommand("info", "describe a volume");
    info.add_to(info_cmd, true);

    CellsOptions cells;
    CLI::App* cells_cmd =
        app.add_subcommand("cells", "census of the 31 cell configurations");
    cells.input.add_to(cells_cmd, true);
    cells_cmd->add_option("--iso", cells.iso,
                          "isovalue (default: the input's suggested one)");
    cells_cmd->add_option("--placement", cells.placement,
                          "points counted with: diagonal | projected")
        ->capture_default_str();

    isoray::cli::add_score_commands(app);

    try {
        // `score` and `compare` run inside parse (CLI11 callbacks), so the
        // parse sits in the same error mapping as the other commands.
        try {
            app.parse(argc, argv);
        } catch (const CLI::ParseError& e) {
            if (e.get_exit_code() == 0) return app.exit(e);
            std::cerr << "isoray: " << e.what() << " (see --help)\n";
            return 2;
        }
        if (*cells_cmd) return run_cells(cells);
        if (*mesh_cmd) return run_mesh(mesh);
        if (*info_cmd) return run_info(info);
        if (app.got_subcommand("score") || app.got_subcommand("compare"))
            return 0;
        // No subcommand: the main job on the built-in default volume.
        MeshOptions job;
        job.input.spec = default_volume_path().string();
        job.out = "isoray-default.ply";
        std::cout << "isoray: no command given; meshing the built-in volume "
                  << job.input.spec << " -> " << job.out
                  << "  (see isoray --help)\n";
        return run_mesh(job);
    } catch (const UsageError& e) {
        std::cerr << "isoray: " << e.what() << "\n";
        return 2;
    } catch (const InvalidInput& e) {
        std::cerr << "isoray: " << e.what() << "\n";
        return 1;
    } catch (const IoError& e) {
        std::cerr << "isoray: " << e.what() << "\n";
        return 1;
    } catch (const std::bad_alloc&) {
        std::cerr << "isoray: out of memory\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "isoray: " << e.what() << "\n";
        return 1;
    }
}
