// terrain: a real elevation model as a volume with overhangs and caves,
// meshed in chunks whose detail follows a camera, flown along a path;
// writes the last frame's chunks as .glb and the fly-through as JSON and a
// PNG plot. `terrain` alone does all of it on the shipped DEM.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "dem.h"
#include "engine/exceptions.h"
#include "engine/quality/plot_report.h"
#include "fly_through.h"
#include "octree/parallel.h"
#include "cli_main.h"
#include "progress.h"
#include "render.h"
#include "terrain_field.h"
#include "terrain_world.h"

namespace fs = std::filesystem;

namespace {

struct Options {
    std::string dem;
    std::string out = "terrain-out";
    std::string camera_path;
    double exaggeration = 10;
    double voxel = 0;
    bool no_caves = false;
    std::string nodata;  // refuse | fill | crop; default refuse, crop for the shipped DEM
    int seed = 1;
    int brick = 32;
    double tolerance = terrain::LodRings{}.base;
    int levels = 4;
    int synthetic = 0;  // pixels a side of a synthetic DEM instead of a file
    int frames = 960;
    double keep_mib = double(terrain::WorldParams{}.kept_bytes >> 20);
    double cache_mib = double(terrain::WorldParams{}.cache_bytes >> 20);
    double budget = 8;  // ms of meshing a frame; 0: no limit
    int threads = 0;
};

fs::path default_dem() {
    const fs::path here = fs::path(TERRAIN_DATA_DIR) / "luxembourg-elev.tif";
    if (fs::exists(here)) return here;
    return fs::path(TERRAIN_INSTALLED_DATA_DIR) / "luxembourg-elev.tif";
}

int run(const Options& o) {
    if (o.frames < 1 || o.frames > 1000000)
        throw isoray::UsageError("--frames must be 1..1000000");
    if (!(o.budget >= 0 && o.budget <= 1e6))
        throw isoray::UsageError("--budget must be 0 (no limit) to 1e6 ms");
    if (!(o.tolerance >= 0 && std::isfinite(o.tolerance)))
        throw isoray::UsageError("--tolerance must be a finite number of voxels >= 0");
    if (o.levels < 0 || o.levels > 8) throw isoray::UsageError("--levels must be 0..8");
    if (o.brick < 8 || o.brick > 256 || (o.brick & (o.brick - 1)) != 0)
        throw isoray::UsageError("--brick must be a power of two from 8 to 256");
    if (o.threads < 0) throw isoray::UsageError("--threads must be >= 0");
    if (!(o.keep_mib >= 0 && o.keep_mib <= 1 << 20))
        throw isoray::UsageError("--keep-mib must be 0 to 1048576");
    if (!(o.cache_mib >= 0 && o.cache_mib <= 1 << 20))
        throw isoray::UsageError("--cache-mib must be 0 to 1048576");
    const isoray::ThreadLimit limit(o.threads);
    if (o.synthetic != 0 && !o.dem.empty())
        throw isoray::UsageError("--synthetic and --dem are either-or");
    const fs::path dem_path = o.synthetic != 0 ? fs::path("synthetic:" + std::to_string(o.synthetic))
                              : o.dem.empty()  ? default_dem()
                                               : fs::path(o.dem);
    // Everything that can be refused is, before any work.
    std::vector<Eigen::Vector3d> path;
    if (!o.camera_path.empty()) path = terrain::read_camera_path(o.camera_path);
    // The shipped DEM covers Luxembourg, no-data outside its border: by
    // default it is cropped to the largest rectangle inside.
    const std::string nodata = !o.nodata.empty() ? o.nodata : o.dem.empty() ? "crop" : "refuse";
    const terrain::NoData mode = nodata == "fill"   ? terrain::NoData::Fill
                                 : nodata == "crop" ? terrain::NoData::Crop
                                 : nodata == "refuse"
                                     ? terrain::NoData::Refuse
                                     : throw isoray::UsageError("--nodata must be refuse, fill or crop, not '" +
                                                                nodata + "'");
    const terrain::Dem dem = o.synthetic != 0 ? terrain::synthetic_dem(o.synthetic, {.seed = o.seed})
                                              : terrain::read_dem(dem_path, {.nodata = mode});
    const terrain::TerrainField field(
        dem, {.exaggeration = o.exaggeration, .voxel = o.voxel, .caves = !o.no_caves,
              .seed = o.seed});
    if (path.empty()) path = terrain::circuit(field, o.frames);
    const auto& g = field.geometry();
    std::cout << "dem:        " << dem_path.string() << "  (" << dem.driver << ", " << dem.width
              << " x " << dem.height << " pixels of " << dem.cell_x << " x " << dem.cell_y
              << " m" << (dem.geographic ? ", from degrees" : "") << ")\n";
    if (dem.filled) std::cout << "no-data:    " << dem.filled << " pixels filled\n";
    if (dem.cropped)
        std::cout << "no-data:    cropped to the largest rectangle without any, " << dem.width
                  << " x " << dem.height << " pixels (" << dem.cropped << " pixels left out)\n";
    std::cout << "volume:     " << g.dims.x() << " x " << g.dims.y() << " x " << g.dims.z()
              << " samples, voxel " << field.voxel() << " m, exaggeration " << o.exaggeration
              << (o.no_caves ? ", no caves" : ", caves and overhangs") << "\n";

    examples::Progress progress("terrain");
    progress.show("meshing chunks", 0, path.size());
    terrain::TerrainWorld world(
        field, {.brick = o.brick,
                .cache_bytes = std::size_t(o.cache_mib * double(1 << 20)),
                .kept_bytes = std::size_t(o.keep_mib * double(1 << 20)),
                .lod = {.base = o.tolerance, .ring = 0, .levels = o.levels}},
        path.front());
    std::cout << "chunks:     " << world.mesher().brick_count() << " of " << o.brick
              << "^3 cells, " << world.triangles() << " triangles, first mesh "
              << world.initial_ms() << " ms\n";
    std::vector<terrain::FlyStep> frames;
    for (std::size_t s = 0; s < path.size(); ++s) {
        progress.show("flying", s, path.size());
        frames.push_back({path[s], world.frame(path[s], o.budget)});
    }
    // The last change in progress, committed so that what is written is
    // the camera's last position's level of detail.
    while (world.changing()) frames.push_back({path.back(), world.frame(path.back(), o.budget)});
    progress.show("writing", path.size(), path.size());

    std::vector<double> ms, jobs, triangles, x, latency;
    std::size_t commits = 0;
    nlohmann::json js = nlohmann::json::array();
    for (std::size_t s = 0; s < frames.size(); ++s) {
        const auto& r = frames[s].report;
        ms.push_back(r.ms);
        jobs.push_back(double(r.jobs));
        triangles.push_back(double(r.triangles));
        x.push_back(double(s));
        nlohmann::json f = {
            {"frame", s},
            {"camera", {frames[s].camera.x(), frames[s].camera.y(), frames[s].camera.z()}},
            {"ms", r.ms},
            {"jobs", r.jobs},
            {"pending", r.pending},
            {"committed", r.committed},
            {"triangles", r.triangles}};
        if (r.committed) {
            ++commits;
            latency.push_back(double(r.latency_frames));
            f["decided"] = r.decided;
            f["leaves_changed"] = r.leaves_changed;
            f["remeshed"] = r.remeshed;
            f["changed"] = r.changed;
            f["latency_frames"] = r.latency_frames;
            f["reused"] = r.reused;
            f["kept_mib"] = double(r.kept_bytes) / double(1 << 20);
        }
        js.push_back(f);
    }
    const examples::Percentiles p = examples::percentiles(ms);
    const examples::Percentiles lat = examples::percentiles(latency);
    std::vector<std::size_t> per_level(std::size_t(o.levels) + 1, 0);
    for (std::size_t b = 0; b < world.mesher().brick_count(); ++b)
        ++per_level[std::size_t(world.level(b))];
    const nlohmann::json report = {
        {"dem", {{"path", dem_path.string()}, {"driver", dem.driver}, {"pixels", {dem.width, dem.height}},
                 {"cell_m", {dem.cell_x, dem.cell_y}}, {"filled", dem.filled}, {"cropped", dem.cropped}}},
        {"volume", {{"dims", {g.dims.x(), g.dims.y(), g.dims.z()}}, {"voxel_m", field.voxel()},
                    {"exaggeration", o.exaggeration}, {"caves", !o.no_caves}}},
        {"chunks", {{"count", world.mesher().brick_count()}, {"brick_cells", o.brick},
                    {"per_level_last_frame", per_level}}},
        {"lod", {{"base_tolerance_voxels", world.lod().base}, {"ring_m", world.lod().ring},
                 {"levels", world.lod().levels}}},
        {"first_mesh_ms", world.initial_ms()},
        {"budget_ms", o.budget},
        {"threads", isoray::available_threads()},
        {"frames", js},
        {"frame_ms", {{"p50", p.p50}, {"p95", p.p95}, {"max", p.max}}},
        {"changes_committed", commits},
        {"latency_frames", {{"p50", lat.p50}, {"p95", lat.p95}, {"max", lat.max}}},
        {"triangles_last_frame", world.triangles()}};

    fs::create_directories(o.out);
    const terrain::TerrainWorld::ChunkNormals normals = world.all_normals();
    world.write_glb(fs::path(o.out) / "terrain.glb", normals);
    examples::write_text(fs::path(o.out) / "fly-through.json", report.dump(2) + "\n");
    isoray::PlotSpec plot;
    plot.title = "Fly-through: per frame";
    plot.x_label = "frame";
    plot.y_label = "ms / brick jobs / ten thousand triangles";
    std::vector<double> kilo;
    for (const double t : triangles) kilo.push_back(t / 10000);
    plot.series = {{"ms", x, ms, true, false},
                   {"brick jobs", x, jobs, true, false},
                   {"ten thousand triangles", x, kilo, true, false}};
    if (o.budget > 0)
        plot.series.push_back({"budget", {0.0, x.back()}, {o.budget, o.budget}, true, false});
    isoray::write_plot_png(plot, fs::path(o.out) / "fly-through.png");
    terrain::render_png(world, normals, fs::path(o.out) / "terrain.png");
    terrain::render_png(world, normals, fs::path(o.out) / "terrain-lod.png", {.by_level = true});

    std::cout << "fly-through: " << frames.size() << " frames, ";
    if (o.budget > 0) std::cout << "a " << o.budget << " ms budget";
    else std::cout << "no budget";
    std::cout << " at " << isoray::available_threads() << " threads: frame ms p50 " << p.p50
              << ", p95 " << p.p95 << ", max " << p.max << "\n"
              << "lod:        " << commits << " changes committed, in p50 " << lat.p50
              << ", max " << lat.max << " frames; " << world.triangles()
              << " triangles at the last frame\n"
              << "output:     " << (fs::path(o.out) / "terrain.glb").string() << ", "
              << (fs::path(o.out) / "fly-through.json").string() << ", "
              << (fs::path(o.out) / "fly-through.png").string() << ", terrain.png, terrain-lod.png\n";
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"terrain: a DEM as a volume with caves, meshed in chunks with camera-driven "
                 "level of detail, flown along a path"};
    Options o;
    app.add_option("--synthetic", o.synthetic,
                   "instead of a DEM, fractal hills of N x N pixels of 30 m, 300 m of relief "
                   "(give --voxel: a quarter pixel is too fine for large N)");
    app.add_option("--dem", o.dem, "elevation model (GeoTIFF, SRTM .hgt, ASCII grid, any GDAL "
                                   "raster; default: the shipped Luxembourg DEM)");
    app.add_option("--out", o.out, "output folder")->capture_default_str();
    app.add_option("--exaggeration", o.exaggeration, "vertical exaggeration (0, 1000]")
        ->capture_default_str();
    app.add_option("--voxel", o.voxel, "voxel side in metres (default: a quarter of a DEM pixel)");
    app.add_flag("--no-caves", o.no_caves, "the ground alone: no overhangs or caves");
    app.add_option("--nodata", o.nodata,
                   "no-data pixels: refuse (the default), fill (from their neighbours) or "
                   "crop (the largest rectangle without any; the shipped DEM's default)");
    app.add_option("--seed", o.seed, "seed of the cave and overhang noise")->capture_default_str();
    app.add_option("--brick", o.brick, "cells per chunk side")->capture_default_str();
    app.add_option("--tolerance", o.tolerance, "voxels, the nearest ring's; doubling per ring")
        ->capture_default_str();
    app.add_option("--levels", o.levels, "rings beyond the nearest")->capture_default_str();
    app.add_option("--frames", o.frames, "frames of the generated circuit")->capture_default_str();
    app.add_option("--budget", o.budget, "ms of meshing a frame (0: every change within its frame)")
        ->capture_default_str();
    app.add_option("--camera-path", o.camera_path,
                   "camera positions, one 'x y z' (metres) a line, instead of the circuit");
    app.add_option("--cache-mib", o.cache_mib, "MiB of field samples kept between reads")
        ->capture_default_str();
    app.add_option("--keep-mib", o.keep_mib,
                   "MiB the engine keeps of the chunks' work between changes of detail")
        ->capture_default_str();
    app.add_option("--threads", o.threads, "worker threads (0 = all)")->capture_default_str();
    return examples::cli_main("terrain", app, argc, argv, [&] { return run(o); });
}
