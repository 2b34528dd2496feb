// The sculpt example: brushes change samples only inside their reach;
// after every edit the world's chunks, stitched, are a closed 2-manifold
// equal bit for bit to the edited field meshed afresh, with the components
// and Euler characteristic the edit makes (a solid added, cut in two, a
// cave dug and filled), on adaptive and uniform chunks, with ties and under
// random edits; the script's format and errors; the command line's files.

#include <stb/stb_image.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "brush.h"
#include "engine/exceptions.h"
#include "script.h"
#include "sculpt_world.h"
#include "tests/support/glb_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace sculpt {
namespace {

namespace fs = std::filesystem;

// A small world: 3 × 3 × 2 chunks of 16³ cells (47 × 47 × 31 samples).
WorldParams small(bool adaptive, double quantum = 0) {
    WorldParams p;
    p.chunks = Eigen::Vector3i(3, 3, 2);
    p.brick = 16;
    p.adaptive = adaptive;
    p.quantum = quantum;
    return p;
}

// The highest sample z at column (x, y) inside the solid (−1: none).
int ground_z(const SculptWorld& w, int x, int y) {
    for (int z = w.geometry().dims.z() - 1; z >= 0; --z)
        if (w.volume().view().value(x, y, z) > 0) return z;
    return -1;
}

Brush sphere(Mode m, Eigen::Vector3d c, double r, double blend = 0) {
    Brush b;
    b.mode = m;
    b.shape = Shape::Sphere;
    b.centre = c;
    b.radius = r;
    b.blend = blend;
    return b;
}

Brush box(Mode m, Eigen::Vector3d c, Eigen::Vector3d half, double blend = 0) {
    Brush b;
    b.mode = m;
    b.shape = Shape::Box;
    b.centre = c;
    b.half = half;
    b.blend = blend;
    return b;
}

// The whole world's mesh after an edit: closed (the world's box closes
// it), 2-manifold, and bit for bit the same field meshed afresh.
isoray::IndexedMesh expect_whole_and_fresh(const SculptWorld& w) {
    const isoray::IndexedMesh joined = w.mesher().stitched().mesh;
    EXPECT_TRUE(isoray::test::is_closed(joined));
    EXPECT_TRUE(isoray::test::is_two_manifold(joined));
    EXPECT_EQ(isoray::test::degenerate_face_count(joined), 0u);
    const isoray::ChunkedMesher fresh(w.source(), w.mesher_params());
    EXPECT_TRUE(fresh.stitched().mesh == joined) << "the edited world differs from a fresh mesh";
    return joined;
}

struct Topology {
    std::size_t components = 0;
    long long chi = 0;
};
Topology topology(const isoray::IndexedMesh& m) {
    return {isoray::test::connected_components(m), isoray::test::euler_characteristic(m)};
}

TEST(SculptBrush, SmoothMinIsAtMostTheMinAndEqualsItBeyondTheBlend) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-5, 5), k(0, 3);
    for (int i = 0; i < 10000; ++i) {
        const double a = u(rng), b = u(rng), r = k(rng);
        const double s = smooth_min(a, b, r);
        EXPECT_LE(s, std::min(a, b));
        EXPECT_GE(s, std::min(a, b) - r / 4);
        if (std::abs(a - b) >= r) {
            EXPECT_EQ(s, std::min(a, b));
        }
        EXPECT_EQ(s, smooth_min(b, a, r));
    }
    EXPECT_EQ(smooth_min(1, 2, 0), 1);
}

TEST(SculptBrush, ShapeDistancesAreExactForSpheresAndBoxes) {
    const Brush s = sphere(Mode::Add, {1, 2, 3}, 2);
    EXPECT_DOUBLE_EQ(shape_distance(s, {1, 2, 3}), 2);
    EXPECT_DOUBLE_EQ(shape_distance(s, {4, 2, 3}), -1);
    const Brush b = box(Mode::Add, {0, 0, 0}, {1, 2, 3});
    EXPECT_DOUBLE_EQ(shape_distance(b, {0, 0, 0}), 1);    // to the nearest face
    EXPECT_DOUBLE_EQ(shape_distance(b, {0, 1.5, 0}), 0.5);
    EXPECT_DOUBLE_EQ(shape_distance(b, {3, 0, 0}), -2);   // to a face
    EXPECT_DOUBLE_EQ(shape_distance(b, {4, 6, 3}), -5);   // to an edge: (3, 4, 0)
}

// Every sample an edit changes lies in the brush's reach and the report's
// bounds; the report counts them; nothing else moves. Brute force over a
// copy of the whole grid, every mode and shape, brushes clipped by the box.
TEST(SculptBrush, EditsChangeOnlySamplesInTheirReachAndReportThemExactly) {
    SculptWorld w(small(false));
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> ux(-4, 50), uz(-4, 34), ur(1, 7), ub(0, 4);
    const Eigen::Vector3i dims = w.geometry().dims;
    for (int e = 0; e < 24; ++e) {
        Brush b;
        b.mode = Mode(e % 4);
        b.shape = Shape((e / 4) % 2);
        b.centre = {ux(rng), ux(rng), uz(rng)};
        b.radius = ur(rng);
        b.half = {ur(rng), ur(rng), ur(rng)};
        b.blend = b.mode == Mode::Add || b.mode == Mode::Subtract ? ub(rng) : 0;
        b.strength = 0.9;
        SCOPED_TRACE(std::string(name(b.mode)) + " " + name(b.shape));
        const std::vector<float> before(w.volume().view().samples<float>().begin(),
                                        w.volume().view().samples<float>().end());
        if (!w.reaches_world(b)) {
            EXPECT_THROW(w.edit(b), isoray::UsageError);
            continue;
        }
        const EditReport r = w.edit(b);
        const std::span<const float> after = w.volume().view().samples<float>();
        const isoray::SampleBox reach_box = reach(b, w.params().truncation);
        std::size_t changed = 0;
        Eigen::Vector3i lo = dims, hi = Eigen::Vector3i::Zero();
        const isoray::VolumeView v = w.volume().view();
        for (int z = 0; z < dims.z(); ++z)
            for (int y = 0; y < dims.y(); ++y)
                for (int x = 0; x < dims.x(); ++x) {
                    const std::size_t i = v.index(x, y, z);
                    if (std::bit_cast<std::uint32_t>(before[i]) ==
                        std::bit_cast<std::uint32_t>(after[i]))
                        continue;
                    ++changed;
                    const Eigen::Vector3i at(x, y, z);
                    EXPECT_TRUE(((at - reach_box.lo).array() >= 0).all() &&
                                ((at - reach_box.lo - reach_box.dims).array() < 0).all());
                    EXPECT_LE(std::abs(after[i]), w.params().truncation);
                    lo = lo.cwiseMin(at);
                    hi = hi.cwiseMax(at + Eigen::Vector3i::Ones());
                }
        EXPECT_EQ(r.samples, changed);
        if (changed > 0) {
            EXPECT_EQ(r.changed.lo, lo);
            EXPECT_EQ(r.changed.dims, hi - lo);
        }
        const Eigen::Vector3d extent =
            b.shape == Shape::Sphere ? Eigen::Vector3d::Constant(b.radius) : b.half;
        const bool inside =
            ((b.centre - extent).array() >= 0).all() &&
            ((b.centre + extent).array() <= (dims.array() - 1).cast<double>()).all();
        EXPECT_EQ(r.clipped, !inside);
    }
}

// The scripted cases of the issue, on adaptive and uniform chunks and on a
// quantized field (ties at the isovalue): a solid added across chunk
// borders, cut in two at a chunk border, a cave dug under the ground and
// filled again, craters at a chunk corner and on the world's box, and a
// smoothing and a set; after each, the whole world checks, and the
// components and χ move as each edit makes them.
class SculptScenario : public ::testing::TestWithParam<std::tuple<bool, double>> {};

TEST_P(SculptScenario, EveryEditLeavesAClosedManifoldEqualToAFreshMeshWithItsTopology) {
    const auto [adaptive, quantum] = GetParam();
    SculptWorld w(small(adaptive, quantum));
    const Topology t0 = topology(expect_whole_and_fresh(w));
    const auto step = [&](const Brush& b) {
        SCOPED_TRACE(std::string(name(b.mode)) + " " + name(b.shape) + " at " +
                     std::to_string(b.centre.x()) + " " + std::to_string(b.centre.y()) + " " +
                     std::to_string(b.centre.z()));
        const EditReport r = w.edit(b);
        EXPECT_GT(r.samples, 0u);
        EXPECT_GT(r.remeshed, 0u);
        return std::pair(r, topology(expect_whole_and_fresh(w)));
    };
    // A bar floating in the air across the chunk borders at x = 15, 31: one
    // more component, a sphere's χ.
    auto [r1, t1] = step(box(Mode::Add, {23, 8, 27}, {18, 1.6, 1.6}));
    EXPECT_EQ(t1.components, t0.components + 1);
    EXPECT_EQ(t1.chi, t0.chi + 2);
    EXPECT_GE(r1.remeshed, 3u);
    // Cut in two at a chunk border.
    auto [r2, t2] = step(box(Mode::Subtract, {15.5, 8, 27}, {1, 4, 4}));
    EXPECT_EQ(t2.components, t1.components + 1);
    EXPECT_EQ(t2.chi, t1.chi + 2);
    // A cave dug under the ground (a void: one more component), then
    // filled (back).
    const int g = ground_z(w, 38, 38);
    ASSERT_GE(g, 8);
    auto [r3, t3] = step(sphere(Mode::Subtract, {38, 38, 3.5}, 2.4));
    EXPECT_EQ(t3.components, t2.components + 1);
    EXPECT_EQ(t3.chi, t2.chi + 2);
    auto [r4, t4] = step(sphere(Mode::Add, {38, 38, 3.5}, 3.2));
    EXPECT_EQ(t4.components, t2.components);
    EXPECT_EQ(t4.chi, t2.chi);
    // A crater at the corner of four chunks, and one on the world's box.
    step(sphere(Mode::Subtract, {15.5, 15.5, double(ground_z(w, 15, 15))}, 4, 1.5));
    auto [r6, t6] = step(sphere(Mode::Subtract, {0, 24, double(ground_z(w, 0, 24))}, 5, 1));
    EXPECT_TRUE(r6.clipped);
    // A solid added on the world's top corner, closed by the box.
    auto [r7, t7] = step(sphere(Mode::Add, {46, 46, 30}, 3));
    EXPECT_TRUE(r7.clipped);
    EXPECT_EQ(t7.components, t6.components + 1);
    // Smoothing the crater's rim, writing a box in the air.
    Brush s = sphere(Mode::Smooth, {15.5, 15.5, double(ground_z(w, 18, 18))}, 6);
    step(s);
    step(box(Mode::Set, {30, 24, 26}, {2, 2, 1.5}));
    // A brush wholly outside the world is refused and changes nothing.
    const isoray::IndexedMesh before = w.mesher().stitched().mesh;
    EXPECT_THROW(w.edit(sphere(Mode::Add, {-20, 10, 10}, 3)), isoray::UsageError);
    EXPECT_TRUE(w.mesher().stitched().mesh == before);
}

INSTANTIATE_TEST_SUITE_P(Chunks, SculptScenario,
                         ::testing::Values(std::tuple(true, 0.0), std::tuple(false, 0.0),
                                           std::tuple(true, 0.25)),
                         [](const auto& info) {
                             return std::string(std::get<0>(info.param) ? "Adaptive" : "Uniform") +
                                    (std::get<1>(info.param) > 0 ? "Ties" : "");
                         });

// Random brushes of every kind anywhere (also past the box), on a field
// quantized so that many samples sit on the isovalue.
TEST(SculptWorld, RandomEditsOnATieFieldKeepTheWholeMeshEqualToAFreshOne) {
    for (const bool adaptive : {true, false}) {
        SCOPED_TRACE(adaptive ? "adaptive" : "uniform");
        // 2³ chunks of 8³ cells (15³ samples): seams on every axis, quick
        // fresh meshes.
        WorldParams p = small(adaptive, 0.5);
        p.chunks = Eigen::Vector3i(2, 2, 2);
        p.brick = 8;
        SculptWorld w(p);
        std::mt19937 rng(adaptive ? 11 : 12);
        std::uniform_real_distribution<double> ux(-2, 16), ur(1, 4), ub(0, 3);
        int edits = 0;
        while (edits < 12) {
            Brush b;
            b.mode = Mode(rng() % 4);
            b.shape = Shape(rng() % 2);
            b.centre = {ux(rng), ux(rng), ux(rng)};
            b.radius = ur(rng);
            b.half = {ur(rng), ur(rng), ur(rng)};
            b.blend = b.mode == Mode::Add || b.mode == Mode::Subtract ? ub(rng) : 0;
            if (!w.reaches_world(b) || w.edit(b).samples == 0) continue;
            ++edits;
            expect_whole_and_fresh(w);
            if (HasFailure()) return;
        }
    }
}

// The chunks of the .glb, welded by position as a consumer would, are the
// world's stitched mesh: closed, 2-manifold, its vertices and χ.
TEST(SculptWorld, GlbChunksWeldIntoTheClosedStitchedMesh) {
    SculptWorld w(small(true));
    w.edit(sphere(Mode::Subtract, {15.5, 15.5, double(ground_z(w, 15, 15))}, 5, 1));
    const isoray::test::TempDir dir;
    w.write_glb(dir.path() / "w.glb");
    const isoray::test::WeldedGlb glb = isoray::test::weld_glb(dir.path() / "w.glb");
    std::size_t non_empty = 0;
    std::set<std::string> names;
    for (std::size_t b = 0; b < w.mesher().brick_count(); ++b)
        if (w.mesher().brick_mesh(b).mesh.face_count() > 0) {
            ++non_empty;
            const Eigen::Vector3i at = w.chunk_at(b);
            names.insert("chunk_" + std::to_string(at.x()) + "_" + std::to_string(at.y()) + "_" +
                         std::to_string(at.z()));
        }
    EXPECT_EQ(glb.nodes, non_empty);
    EXPECT_EQ(std::set<std::string>(glb.names.begin(), glb.names.end()), names);
    const isoray::IndexedMesh stitched = w.mesher().stitched().mesh;
    EXPECT_EQ(glb.mesh.points_world.size(), isoray::test::referenced_vertex_count(stitched));
    EXPECT_TRUE(isoray::test::is_closed(glb.mesh));
    EXPECT_TRUE(isoray::test::is_two_manifold(glb.mesh));
    EXPECT_EQ(isoray::test::euler_characteristic(glb.mesh),
              isoray::test::euler_characteristic(stitched));
}

TEST(SculptScript, StrokesExpandToEvenlySpacedEditsAndKeysAreRead) {
    std::istringstream in(
        "# a comment\n"
        "\n"
        "subtract sphere 1 2 3 radius=4 blend=1.5   # trailing comment\n"
        "add box 0 0 0 to 10 0 -5 steps 3 half=1,2,3\n"
        "smooth sphere 5 5 5 radius=2 strength=0.5\n"
        "set box 1 1 1 half=2,2,2\n"
        "player 7 8 9\n");
    const std::vector<ScriptEdit> e = parse_script(in, "s", 4);
    ASSERT_EQ(e.size(), 7u);
    EXPECT_TRUE(e[6].player);
    EXPECT_EQ(e[6].at, Eigen::Vector3d(7, 8, 9));
    EXPECT_EQ(e[6].line, 7);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_FALSE(e[i].player);
    EXPECT_EQ(e[0].line, 3);
    EXPECT_EQ(e[0].brush.mode, Mode::Subtract);
    EXPECT_EQ(e[0].brush.radius, 4);
    EXPECT_EQ(e[0].brush.blend, 1.5);
    EXPECT_EQ(e[0].brush.centre, Eigen::Vector3d(1, 2, 3));
    for (int i = 0; i < 3; ++i) {
        EXPECT_EQ(e[std::size_t(1 + i)].line, 4);
        EXPECT_EQ(e[std::size_t(1 + i)].brush.shape, Shape::Box);
        EXPECT_EQ(e[std::size_t(1 + i)].brush.half, Eigen::Vector3d(1, 2, 3));
        EXPECT_EQ(e[std::size_t(1 + i)].brush.centre, Eigen::Vector3d(5.0 * i, 0, -2.5 * i));
    }
    EXPECT_EQ(e[4].brush.mode, Mode::Smooth);
    EXPECT_EQ(e[4].brush.strength, 0.5);
    EXPECT_EQ(e[5].brush.mode, Mode::Set);
}

TEST(SculptScript, MalformedLinesAreRefusedNamingTheLine) {
    for (const std::string line : {
             "dig sphere 1 2 3 radius=1", "add cone 1 2 3 radius=1", "add sphere 1 2 radius=1",
             "add sphere 1 2 x radius=1", "add sphere 1 2 3", "add sphere 1 2 3 radius=0",
             "add sphere 1 2 3 radius=-1", "add sphere 1 2 3 radius=nan",
             "add sphere 1 2 3 half=1,1,1", "add box 1 2 3 half=1,1", "add box 1 2 3 half=1,0,1",
             "add sphere 1 2 3 radius=1 blend=5", "add sphere 1 2 3 radius=1 strength=1",
             "smooth sphere 1 2 3 radius=1 strength=0", "add sphere 1 2 3 to 4 5 6 radius=1",
             "add sphere 1 2 3 to 4 5 6 steps 1 radius=1",
             "add sphere 1 2 3 to 4 5 6 steps 2.5 radius=1", "add sphere 1 2 3 radius",
             "add sphere 1e400 2 3 radius=1", "\x01\x02 binary", "player 1 2",
             "player 1 2 3 4", "player x 2 3"}) {
        SCOPED_TRACE(line);
        std::istringstream in("# ok\nadd sphere 1 2 3 radius=1\n" + line + "\n");
        try {
            parse_script(in, "edits.txt", 4);
            ADD_FAILURE() << "accepted";
        } catch (const isoray::UsageError& e) {
            EXPECT_EQ(std::string(e.what()).rfind("edits.txt:3: ", 0), 0u) << e.what();
        }
    }
    EXPECT_THROW(read_script("/nonexistent/edits.txt", 4), isoray::UsageError);
}

isoray::test::CommandRun sculpt(const std::string& args, const std::string& cwd = "") {
    return isoray::test::run_command(SCULPT_CLI, args, cwd);
}

// A short script for the small world.
const char* kScript =
    "subtract sphere 15.5 15.5 14 radius=4 blend=1\n"
    "add box 23 8 27 to 30 8 27 steps 3 half=6,1.5,1.5 blend=1\n"
    "smooth sphere 15.5 15.5 14 radius=5\n"
    "subtract sphere 0 24 12 radius=5\n";

TEST(SculptCli, WritesTheGlbPictureAndLatencyReportOfAScript) {
    const isoray::test::TempDir dir;
    std::ofstream(dir.path() / "edits.txt") << kScript;
    const fs::path out = dir.path() / "out";
    const isoray::test::CommandRun r = sculpt("--chunks 3 3 2 --brick 16 --script '" +
                         (dir.path() / "edits.txt").string() + "' --out '" + out.string() + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    for (const char* f : {"world.glb", "world.png", "edits.json", "latency.png"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
    std::ifstream f(out / "edits.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    ASSERT_EQ(j["edits"].size(), 6u);
    EXPECT_EQ(j["edits"][1]["line"], 2);
    EXPECT_EQ(j["edits"][3]["mode"], "add");
    EXPECT_TRUE(j["equals_fresh_mesh"].get<bool>());
    EXPECT_EQ(j["clipped_edits"], 1);
    EXPECT_TRUE(j["edits"][5]["clipped"].get<bool>());
    for (const auto& e : j["edits"]) {
        EXPECT_GE(e["ms"].get<double>(), e["mesh_ms"].get<double>());
        EXPECT_GE(e["chunks_remeshed"].get<std::size_t>(), e["chunks_changed"].get<std::size_t>());
    }
    EXPECT_LE(j["edit_ms"]["p50"].get<double>(), j["edit_ms"]["p95"].get<double>());
    EXPECT_LE(j["edit_ms"]["p95"].get<double>(), j["edit_ms"]["max"].get<double>());
    EXPECT_EQ(j["edits"].back()["triangles"], j["triangles"]);
    // The .glb as written: the world, closed and 2-manifold.
    const isoray::test::WeldedGlb glb = isoray::test::weld_glb(out / "world.glb");
    EXPECT_EQ(glb.mesh.points_world.size(), j["vertices"].get<std::size_t>());
    EXPECT_EQ(glb.mesh.triangles.size(), j["triangles"].get<std::size_t>());
    EXPECT_TRUE(isoray::test::is_closed(glb.mesh));
    EXPECT_TRUE(isoray::test::is_two_manifold(glb.mesh));
    // The picture shows shaded ground, not one flat colour.
    int wd = 0, ht = 0, ch = 0;
    unsigned char* px = stbi_load((out / "world.png").string().c_str(), &wd, &ht, &ch, 3);
    ASSERT_NE(px, nullptr);
    std::set<std::uint32_t> colours;
    for (int i = 0; i < wd * ht; i += 7)
        colours.insert(std::uint32_t(px[3 * i]) << 16 | std::uint32_t(px[3 * i + 1]) << 8 |
                       px[3 * i + 2]);
    stbi_image_free(px);
    EXPECT_GT(colours.size(), 200u);
}

TEST(SculptCli, BadInputIsAClearErrorWithNothingWritten) {
    const isoray::test::TempDir dir;
    const fs::path out = dir.path() / "out";
    const auto script = [&](const std::string& name, const std::string& text) {
        std::ofstream(dir.path() / name) << text;
        return "--script '" + (dir.path() / name).string() + "'";
    };
    struct Case {
        std::string args;
        std::string says;
    };
    for (const Case& c : {
             Case{script("a.txt", "add sphere 1 2 3 radius=1\nadd sphere 1 2 3 radius=-1\n"),
                  "a.txt:2: "},
             Case{script("b.txt", "# nothing\n"), "no edits"},
             Case{script("c.txt", "add sphere 1 2 3 radius=1\nadd sphere 900 2 3 radius=1\n"),
                  "c.txt:2: the brush lies outside the world's box"},
             Case{"--script '" + (dir.path() / "none.txt").string() + "'", "cannot open"},
             Case{"--brick 12 --chunks 3 3 2", "power of two"},
             Case{"--chunks 0 1 1 --brick 16", "chunks"},
             Case{"--tolerance -1", "tolerance"},
             Case{"--threads -1", "--threads"},
             Case{"--frobnicate", ""},
         }) {
        SCOPED_TRACE(c.args);
        const bool own_world = c.args.find("--chunks") != std::string::npos;
        const isoray::test::CommandRun r = sculpt(c.args + (own_world ? "" : " --chunks 3 3 2 --brick 16") +
                             " --out '" + out.string() + "'");
        EXPECT_EQ(r.status, 2) << r.out;
        EXPECT_NE(r.out.find(c.says), std::string::npos) << r.out;
        EXPECT_FALSE(fs::exists(out));
    }
}

}  // namespace
}  // namespace sculpt
