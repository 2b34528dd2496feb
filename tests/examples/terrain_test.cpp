// The terrain example: the chunks of a camera-driven level of detail,
// joined as a consumer joins them (by key, and by float position from the
// .glb), are closed everywhere but on the terrain's outer box, 2-manifold,
// with the uniform mesh's components and Euler characteristic, after every
// step of a fly-through and for tolerances jumping several levels between
// neighbours; the DEM reader's geometry and no-data rules; the command
// line's files and exit codes.

#include <stb/stb_image.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dem.h"
#include "engine/exceptions.h"
#include "engine/region/mesh_region.h"
#include "fly_through.h"
#include "render.h"
#include "terrain_field.h"
#include "terrain_world.h"
#include "octree/parallel.h"
#include "tests/support/chunked_checks.h"
#include "tests/support/glb_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace terrain {
namespace {

namespace fs = std::filesystem;

const fs::path kDem = fs::path(ISORAY_REPO_DATA_DIR) / "luxembourg-elev.tif";

// A coarse terrain (voxel 500 m: 66 × 69 × 17 samples) so that the suite
// stays quick; caves and overhangs on.
const Dem& dem() {
    static const Dem d = read_dem(kDem, {.nodata = NoData::Crop});
    return d;
}
TerrainField coarse_field() { return TerrainField(dem(), {.voxel = 500}); }

// Boundary edges of `m` (in one face) with an end off the grid's outer box.
std::size_t inner_boundary_edges(const isoray::IndexedMesh& m, const isoray::VolumeGeometry& g) {
    const Eigen::Vector3d lo = g.origin_world;
    const Eigen::Vector3d hi =
        g.origin_world + (g.dims.cast<double>().array() - 1).matrix().cwiseProduct(g.spacing_world);
    const double eps = 1e-9 * (hi - lo).norm();
    const auto on_box = [&](const Eigen::Vector3d& p) {
        return ((p - lo).array().abs() < eps).any() || ((p - hi).array().abs() < eps).any();
    };
    std::size_t inner = 0;
    for (const auto& [edge, use] : isoray::test::edge_uses(m))
        if (use.count == 1 && !(on_box(m.points_world[edge.first]) && on_box(m.points_world[edge.second])))
            ++inner;
    return inner;
}

// The uniform exact mesh of the whole grid, from the same source.
isoray::IndexedMesh uniform_mesh(const isoray::SampleSource& s) {
    return isoray::mesh_region(s, isoray::cell_grid(s.geometry(), false),
                               isoray::DualContourParams{})
        .mesh;
}

void expect_seamless(const isoray::ChunkedMesher& mesher, const isoray::IndexedMesh& uniform,
                     const isoray::VolumeGeometry& g) {
    const isoray::IndexedMesh joined = mesher.stitched().mesh;
    EXPECT_GT(joined.face_count(), 0u);
    EXPECT_EQ(inner_boundary_edges(joined, g), 0u);
    EXPECT_EQ(isoray::test::non_manifold_edge_count(joined), 0u);
    EXPECT_TRUE(isoray::test::is_two_manifold(joined));
    EXPECT_EQ(isoray::test::connected_components(joined),
              isoray::test::connected_components(uniform));
    EXPECT_EQ(isoray::test::euler_characteristic(joined),
              isoray::test::euler_characteristic(uniform));
}

TEST(Terrain, EveryFlyThroughStepIsSeamlessWithTheUniformTopology) {
    const TerrainField field = coarse_field();
    const auto path = circuit(field, 4);
    TerrainWorld world(field, {.brick = 8, .lod = {.base = 0.5, .ring = 4000, .levels = 4}},
                       path.front());
    const isoray::IndexedMesh uniform = uniform_mesh(world.source());
    expect_seamless(world.mesher(), uniform, field.geometry());
    std::set<int> levels;
    for (const auto& camera : path) {
        SCOPED_TRACE(camera.transpose());
        const FrameReport r = world.move_camera(camera);
        EXPECT_EQ(r.triangles, world.triangles());
        for (std::size_t b = 0; b < world.mesher().brick_count(); ++b) levels.insert(world.level(b));
        expect_seamless(world.mesher(), uniform, field.geometry());
    }
    EXPECT_GE(levels.size(), 3u);  // several rings took part
}

// Frames with a budget too small for any job (one runs): a change in progress never
// shows (every frame shows the meshes of the last commit), each commit is
// seamless with the uniform topology, a change takes several frames, and
// once settled the chunks are bit for bit a world built at the last camera.
TEST(Terrain, BudgetedFramesShowOnlyCommittedSeamlessStates) {
    const TerrainField field = coarse_field();
    const auto path = circuit(field, 4);
    const WorldParams params{.brick = 8, .lod = {.base = 0.5, .ring = 4000, .levels = 4}};
    TerrainWorld world(field, params, path.front());
    const isoray::IndexedMesh uniform = uniform_mesh(world.source());
    const auto shown = [&] {
        std::vector<isoray::RegionMesh> m;
        for (std::size_t b = 0; b < world.mesher().brick_count(); ++b)
            m.push_back(world.mesher().brick_mesh(b));
        return m;
    };
    std::vector<isoray::RegionMesh> last = shown();
    std::size_t commits = 0, longest = 0;
    for (const auto& camera : path) {
        SCOPED_TRACE(camera.transpose());
        do {
            const FrameReport r = world.frame(camera, 1e-6);
            EXPECT_EQ(r.jobs, world.changing() || r.committed ? 1u : 0u);
            EXPECT_EQ(r.triangles, world.triangles());
            if (r.committed) {
                ++commits;
                longest = std::max(longest, r.latency_frames);
                expect_seamless(world.mesher(), uniform, field.geometry());
                last = shown();
            } else {
                const auto now = shown();
                for (std::size_t b = 0; b < now.size(); ++b)
                    ASSERT_TRUE(isoray::test::same_mesh(now[b], last[b])) << "chunk " << b;
            }
        } while (world.changing());
    }
    EXPECT_GE(commits, 2u);
    EXPECT_GT(longest, 1u);
    const TerrainWorld direct(field, params, path.back());
    for (std::size_t b = 0; b < world.mesher().brick_count(); ++b)
        EXPECT_TRUE(isoray::test::same_mesh(world.mesher().brick_mesh(b),
                                            direct.mesher().brick_mesh(b)))
            << "chunk " << b;
}

TEST(Terrain, ToleranceJumpsOfSeveralLevelsBetweenChunksLeaveNoCrack) {
    const TerrainField field = coarse_field();
    TerrainWorld world(field, {.brick = 8, .lod = {.base = 0.25, .ring = 1e9, .levels = 0}},
                       Eigen::Vector3d::Zero());
    const isoray::IndexedMesh uniform = uniform_mesh(world.source());
    // A checkerboard of 0.25 and 4 voxels: every seam between 4 levels.
    auto& mesher = const_cast<isoray::ChunkedMesher&>(world.mesher());
    mesher.set_level_of_detail([](const isoray::CellBox& b) {
        const Eigen::Vector3i at = b.lo / 8;
        return (at.x() + at.y() + at.z()) % 2 == 0 ? 0.25 : 4.0;
    });
    expect_seamless(mesher, uniform, field.geometry());
    // The coarse chunks did coarsen, and the check sees a lone chunk's
    // open seams.
    EXPECT_LT(mesher.stitched().mesh.face_count(), uniform.face_count());
    std::size_t open_seams = 0;
    for (std::size_t b = 0; b < mesher.brick_count(); ++b)
        open_seams += inner_boundary_edges(mesher.brick_mesh(b).mesh, field.geometry());
    EXPECT_GT(open_seams, 0u);
}

// The .glb's chunks welded by float position, as any consumer would: the
// seams close (no inner boundary edge), and the weld finds exactly the
// stitched mesh's vertices.
TEST(Terrain, GlbChunksWeldByPositionIntoTheStitchedMesh) {
    const TerrainField field = coarse_field();
    TerrainWorld world(field, {.brick = 8, .lod = {.base = 0.5, .ring = 4000, .levels = 4}},
                       circuit(field, 4)[1]);
    const isoray::test::TempDir dir;
    world.write_glb(dir.path() / "t.glb");
    const isoray::test::WeldedGlb glb = isoray::test::weld_glb(dir.path() / "t.glb");
    const isoray::IndexedMesh& welded = glb.mesh;
    std::size_t non_empty = 0;
    for (std::size_t b = 0; b < world.mesher().brick_count(); ++b)
        non_empty += world.mesher().brick_mesh(b).mesh.face_count() > 0;
    ASSERT_EQ(glb.nodes, non_empty);
    const isoray::IndexedMesh stitched = world.mesher().stitched().mesh;
    EXPECT_EQ(welded.points_world.size(), isoray::test::referenced_vertex_count(stitched));
    EXPECT_EQ(inner_boundary_edges(welded, field.geometry()), 0u);
    EXPECT_TRUE(isoray::test::is_two_manifold(welded));
    EXPECT_EQ(isoray::test::euler_characteristic(welded),
              isoray::test::euler_characteristic(stitched));
}

// Normals point out of the ground: against the field's gradient, and up on
// open flat ground.
TEST(Terrain, TheFieldIsPositiveInTheGroundAndItsSurfaceIsNoHeightField) {
    const TerrainField field = coarse_field();
    const auto& g = field.geometry();
    const double x = 10 * field.voxel(), y = 12 * field.voxel();
    EXPECT_GT(field({x, y, g.origin_world.z()}), 0);  // the grid's floor is ground
    EXPECT_LT(field({x, y, g.origin_world.z() + (g.dims.z() - 1) * field.voxel()}), 0);
    // Somewhere a vertical line crosses the surface more than once: an
    // overhang or a cave.
    bool folded = false;
    for (int j = 0; j < g.dims.y() && !folded; ++j)
        for (int i = 0; i < g.dims.x() && !folded; ++i) {
            int crossings = 0;
            double last = field({i * field.voxel(), j * field.voxel(), g.origin_world.z()});
            for (int k = 1; k < g.dims.z(); ++k) {
                const double v = field({i * field.voxel(), j * field.voxel(),
                                        g.origin_world.z() + k * field.voxel()});
                crossings += (v > 0) != (last > 0);
                last = v;
            }
            folded = crossings > 1;
        }
    EXPECT_TRUE(folded);
    const TerrainField plain(dem(), {.voxel = 500, .caves = false});
    EXPECT_DOUBLE_EQ(plain({x, y, 100.0}), plain.ground(x, y) - 100.0);
}

// The synthetic DEM: the size asked, heights within [0, relief] using
// most of it, the same for the same seed and another for another, and a
// size out of range is a usage error.
TEST(Terrain, SyntheticDemsSpanTheirReliefAndFollowTheirSeed) {
    const Dem a = synthetic_dem(64, {.cell = 30, .relief = 300, .seed = 3});
    ASSERT_EQ(a.width, 64);
    ASSERT_EQ(a.height, 64);
    ASSERT_EQ(a.elevation.size(), 64u * 64u);
    EXPECT_EQ(a.cell_x, 30);
    const auto [lo, hi] = std::minmax_element(a.elevation.begin(), a.elevation.end());
    EXPECT_GE(*lo, 0);
    EXPECT_LE(*hi, 300);
    EXPECT_GT(*hi - *lo, 100);
    EXPECT_EQ(synthetic_dem(64, {.seed = 3}).elevation, a.elevation);
    EXPECT_NE(synthetic_dem(64, {.seed = 4}).elevation, a.elevation);
    EXPECT_THROW(synthetic_dem(1), isoray::UsageError);
    EXPECT_THROW(synthetic_dem(kMaxSyntheticPixels + 1), isoray::UsageError);
}

TEST(Terrain, TheShippedDemIsReadInMetresAndCroppedToItsData) {
    const Dem full_refused = [] {
        try {
            (void)read_dem(kDem);
        } catch (const isoray::InvalidInput& e) {
            EXPECT_NE(std::string(e.what()).find("no-data pixels"), std::string::npos) << e.what();
            return Dem{};
        }
        ADD_FAILURE() << "the DEM's no-data pixels were not refused";
        return Dem{};
    }();
    (void)full_refused;
    const Dem& d = dem();
    EXPECT_EQ(d.driver, "GTiff");
    EXPECT_TRUE(d.geographic);
    // 30 arc-seconds at about 49.8° N: ~600 m east, ~927 m north.
    EXPECT_NEAR(d.cell_x, 600, 10);
    EXPECT_NEAR(d.cell_y, 927, 5);
    EXPECT_GT(d.cropped, 0u);
    for (const double h : d.elevation) {
        EXPECT_GT(h, 100);  // Luxembourg lies between about 130 and 560 m
        EXPECT_LT(h, 600);
    }
    const Dem filled = read_dem(kDem, {.nodata = NoData::Fill});
    EXPECT_EQ(filled.cropped, 0u);
    EXPECT_GT(filled.filled, 0u);
    EXPECT_EQ(filled.width * filled.height, int(filled.elevation.size()));
}

// An ESRI ASCII grid written here: holes refused, named; filled on request.
TEST(Terrain, AsciiGridWithHolesIsRefusedOrFilledAndAMissingFileIsAnIoError) {
    const isoray::test::TempDir dir;
    const fs::path grid = dir.path() / "holes.asc";
    {
        std::ofstream f(grid);
        f << "ncols 4\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 30\nNODATA_value -9999\n"
             "10 11 12 13\n10 -9999 12 13\n10 11 12 13\n";
    }
    try {
        (void)read_dem(grid);
        ADD_FAILURE() << "no error";
    } catch (const isoray::InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("1 no-data pixels, the first at (column 1, row 1)"),
                  std::string::npos)
            << e.what();
    }
    const Dem d = read_dem(grid, {.nodata = NoData::Fill});
    EXPECT_EQ(d.filled, 1u);
    EXPECT_GT(d.at(1, 1), 9.9);
    EXPECT_LT(d.at(1, 1), 13.1);
    EXPECT_DOUBLE_EQ(d.cell_x, 30);
    EXPECT_FALSE(d.geographic);
    EXPECT_THROW((void)read_dem(dir.path() / "missing.tif"), isoray::IoError);
    const fs::path junk = dir.path() / "junk.tif";
    std::ofstream(junk) << "not a raster";
    EXPECT_THROW((void)read_dem(junk), isoray::IoError);
}

// The pictures are of something: most pixels are not the sky, the
// shading makes many colours, and the rings image is another picture.
TEST(Terrain, RendersAreNotBlank) {
    const TerrainField field = coarse_field();
    const TerrainWorld world(field, {.brick = 8, .lod = {.base = 0.5, .ring = 4000, .levels = 4}},
                             circuit(field, 4)[0]);
    const isoray::test::TempDir dir;
    render_png(world, dir.path() / "h.png", {.width = 320, .height = 200});
    render_png(world, dir.path() / "l.png", {.width = 320, .height = 200, .by_level = true});
    const auto load = [](const fs::path& f) {
        int w = 0, h = 0, n = 0;
        unsigned char* p = stbi_load(f.string().c_str(), &w, &h, &n, 4);
        EXPECT_NE(p, nullptr) << f;
        EXPECT_EQ(w, 320);
        EXPECT_EQ(h, 200);
        std::vector<std::array<unsigned char, 4>> px;
        if (p == nullptr) return px;
        for (int i = 0; i < w * h; ++i) px.push_back({p[4 * i], p[4 * i + 1], p[4 * i + 2], p[4 * i + 3]});
        stbi_image_free(p);
        return px;
    };
    const auto height = load(dir.path() / "h.png");
    const auto rings = load(dir.path() / "l.png");
    ASSERT_EQ(height.size(), rings.size());
    ASSERT_FALSE(height.empty());
    const auto sky = height.front();  // a corner: above the terrain
    std::size_t ground = 0, differ = 0;
    std::set<std::array<unsigned char, 4>> colours;
    for (std::size_t i = 0; i < height.size(); ++i) {
        ground += height[i] != sky;
        differ += height[i] != rings[i];
        colours.insert(height[i]);
    }
    EXPECT_GT(ground, height.size() / 4);
    EXPECT_GT(colours.size(), 200u);
    EXPECT_GT(differ, height.size() / 5);
}

using CliRun = isoray::test::CommandRun;
CliRun run(const std::string& args) { return isoray::test::run_command(TERRAIN_CLI, args); }

TEST(TerrainCli, WritesTheGlbJsonAndPlotOfAFlyThrough) {
    const isoray::test::TempDir dir;
    const fs::path out = dir.path() / "out";
    const CliRun r = run("--voxel 500 --brick 16 --frames 4 --out '" + out.string() + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("cropped to the largest rectangle"), std::string::npos) << r.out;
    for (const char* f : {"terrain.glb", "fly-through.json", "fly-through.png", "terrain.png",
                          "terrain-lod.png"})
        EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
    std::ifstream f(out / "fly-through.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    // Four frames of the circuit, and as many at its end as the last
    // change needs.
    ASSERT_GE(j["frames"].size(), 4u);
    std::size_t commits = 0;
    for (const auto& s : j["frames"]) {
        EXPECT_GE(s["ms"].get<double>(), 0);
        EXPECT_GT(s["triangles"].get<std::size_t>(), 0u);
        if (s["committed"].get<bool>()) {
            ++commits;
            EXPECT_GE(s["latency_frames"].get<std::size_t>(), 1u);
            EXPECT_GE(s["remeshed"].get<std::size_t>(), s["changed"].get<std::size_t>());
        }
    }
    EXPECT_EQ(j["changes_committed"].get<std::size_t>(), commits);
    EXPECT_EQ(j["frames"].back()["pending"], 0);
    EXPECT_EQ(j["frames"].back()["triangles"], j["triangles_last_frame"]);
    EXPECT_EQ(j["budget_ms"].get<double>(), 8.0);
    EXPECT_GT(isoray::test::weld_glb(out / "terrain.glb").nodes, 1u);
}

TEST(TerrainCli, MeshesASyntheticDemInsteadOfAFile) {
    const isoray::test::TempDir dir;
    const fs::path out = dir.path() / "out";
    const CliRun r = run("--synthetic 48 --voxel 200 --brick 16 --frames 2 --out '" +
                         out.string() + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    std::ifstream f(out / "fly-through.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["dem"]["driver"], "synthetic");
    EXPECT_EQ(j["dem"]["pixels"][0], 48);
    EXPECT_GT(j["triangles_last_frame"].get<std::size_t>(), 0u);
}

TEST(TerrainCli, BadInputIsAClearErrorWithNothingWritten) {
    const isoray::test::TempDir dir;
    const fs::path out = dir.path() / "out";
    const fs::path path_file = dir.path() / "path.txt";
    std::ofstream(path_file) << "# x y z\n1000 2000 3000\n1000 two 3000\n";
    struct Case {
        std::string args;
        int status;
        std::string says;
    };
    for (const Case& c : {
             Case{"--dem '" + (dir.path() / "none.tif").string() + "'", 1, "no such file"},
             Case{"--exaggeration 0", 2, "--exaggeration"},
             Case{"--exaggeration 1e9", 2, "--exaggeration"},
             Case{"--dem '" + kDem.string() + "'", 1, "no-data pixels"},
             Case{"--nodata sometimes", 2, "--nodata"},
             Case{"--brick 12", 2, "--brick"},
             Case{"--frames 0", 2, "--frames"},
             Case{"--budget -1", 2, "--budget"},
             Case{"--synthetic 1", 2, "--synthetic"},
             Case{"--synthetic 64 --dem '" + kDem.string() + "'", 2, "either-or"},
             Case{"--camera-path '" + path_file.string() + "'", 2, "line 3"},
             Case{"--frobnicate", 2, ""},
         }) {
        SCOPED_TRACE(c.args);
        const CliRun r = run(c.args + " --voxel 500 --out '" + out.string() + "'");
        EXPECT_EQ(r.status, c.status) << r.out;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << r.out;
        EXPECT_FALSE(fs::exists(out));
    }
}

}  // namespace
}  // namespace terrain
