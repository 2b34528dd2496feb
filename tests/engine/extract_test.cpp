// isoray::extract against the per-method calls it stands for: the same
// meshes bit for bit for every method and option, any thread count and
// policy, with or without a workspace; empty regions give empty meshes;
// options a method cannot honour are refused.
#include "engine/extract.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "tests/support/extract_checks.h"

namespace isoray {
namespace {

using test::ExtractInput;
using test::expect_same_mesh;

// Every method and every combination of its options, against its own call,
// on a real volume, a random field and a tie field small enough for the
// sanitizer jobs (extract_slow_test.cpp: the nut and a 20³ random field).
TEST(Extract, EveryMethodAndOptionGivesThePerMethodMeshBitForBit) {
    std::vector<ExtractInput> in;
    in.push_back(
        {"heart", read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/heart.nhdr").volume, 100.5});
    in.push_back({"random", read_volume("gen:random:12:seed=3").volume, 0.5});
    in.push_back({"ties", test::tie_field(), 2.0});
    int meshes = 0;
    for (const ExtractInput& x : in)
        meshes += test::expect_every_method_and_option_is_the_per_method_mesh(x);
    RecordProperty("meshes", meshes);
}

TEST(Extract, DefaultCallIsTheEmbeddedProjectedTriangleDualMesh) {
    const Volume vol = read_volume("gen:torus:40").volume;
    const ExtractResult e = extract(vol.view(), {.isovalue = 0.0});
    expect_same_mesh(e.mesh, dual_contour(vol.view(), {.isovalue = 0.0}).mesh, "default");
    EXPECT_EQ(e.stats.method, Method::Dual);
    EXPECT_TRUE(e.mesh.quads.empty());
    EXPECT_GT(e.mesh.triangles.size(), 1000u);
}

TEST(Extract, StatsCountTheMeshAndCarryTheMethodsOwn) {
    const Volume vol = read_volume("gen:sphere:32").volume;
    for (Method m : {Method::Dual, Method::Adaptive, Method::MarchingCubes}) {
        const ExtractResult e = extract(vol.view(), {.isovalue = 0.5, .method = m});
        EXPECT_EQ(e.stats.method, m);
        EXPECT_EQ(e.stats.vertices, e.mesh.points_world.size());
        EXPECT_EQ(e.stats.triangles, e.mesh.triangles.size());
        EXPECT_EQ(e.stats.quads, e.mesh.quads.size());
        EXPECT_EQ(e.stats.detail.index(), std::size_t(m));
    }
    const ExtractResult d = extract(vol.view(), {.isovalue = 0.5});
    EXPECT_GT(std::get<DualContourStats>(d.stats.detail).active_cells, 0u);
}

// A 32³ gyroid (extract_slow_test.cpp: 48³).
TEST(Extract, ThreadCountsGiveTheSameMesh) {
    test::expect_thread_counts_give_the_same_mesh(read_volume("gen:gyroid:32").volume, 0.0);
}

// A region the surface misses (a game chunk in the air) is an empty mesh,
// not an error, for every method.
TEST(Extract, EmptyRegionGivesAnEmptyMesh) {
    const Volume vol = read_volume("gen:sphere:24").volume;
    for (Method m : {Method::Dual, Method::Adaptive, Method::MarchingCubes})
        for (double iso : {-1e9, 1e9}) {
            const ExtractResult e = extract(vol.view(), {.isovalue = iso, .method = m});
            EXPECT_TRUE(e.mesh.points_world.empty());
            EXPECT_TRUE(e.mesh.triangles.empty());
            EXPECT_TRUE(e.mesh.quads.empty());
        }
}

TEST(Extract, OptionsAMethodCannotHonourAreRefused) {
    const Volume vol = read_volume("gen:sphere:16").volume;
    const VolumeView v = vol.view();
    EXPECT_THROW(extract(v, {.method = Method::Adaptive, .tolerance = -1.0}), InvalidInput);
    EXPECT_THROW(extract(v, {.method = Method::Adaptive, .tolerance = NAN}), InvalidInput);
    EXPECT_THROW(extract(v, {.method = Method::MarchingCubes, .faces = FaceKind::Quads}),
                 InvalidInput);
    EXPECT_THROW(extract(v, {.method = Method::MarchingCubes, .close_boundary = true}),
                 InvalidInput);
    EXPECT_THROW(extract(v, {.method = Method::MarchingCubes, .embedded = false}), InvalidInput);
    EXPECT_THROW(extract(v, {.threads = -1}), InvalidInput);
    // The tolerance means nothing to the other methods.
    EXPECT_NO_THROW(extract(v, {.isovalue = 0.5, .tolerance = -1.0}));
}

// An isovalue slider: the workspace and recycled results give the meshes of
// fresh calls, and keep their buffers between calls.
TEST(Extract, WorkspaceGivesTheMeshesOfFreshCalls) {
    const Volume vol = read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/nut.nhdr").volume;
    ExtractWorkspace ws;
    for (double iso : {60.0, 127.5, 200.0, 127.5}) {
        ExtractResult r = extract(vol.view(), {.isovalue = iso}, ws);
        expect_same_mesh(r.mesh, extract(vol.view(), {.isovalue = iso}).mesh,
                    "iso " + std::to_string(iso));
        ws.recycle(std::move(r));
    }
    EXPECT_GT(ws.capacity_bytes(), 0u);
}

}  // namespace
}  // namespace isoray
