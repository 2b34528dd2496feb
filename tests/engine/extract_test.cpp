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

namespace isoray {
namespace {

void expect_same(const IndexedMesh& a, const IndexedMesh& b, const std::string& what) {
    ASSERT_EQ(a.points_world.size(), b.points_world.size()) << what;
    ASSERT_EQ(a.triangles, b.triangles) << what;
    ASSERT_EQ(a.quads, b.quads) << what;
    for (std::size_t i = 0; i < a.points_world.size(); ++i)
        ASSERT_EQ(a.points_world[i], b.points_world[i]) << what << " vertex " << i;
}

struct Input {
    std::string name;
    Volume volume;
    double iso;
};

// A quantised field: integers 0–4 from a fixed pattern, iso 2, so samples
// at iso (ties) are everywhere.
Volume tie_field() {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(9, 8, 7);
    Volume v(g, DType::Float32);
    auto s = v.samples<float>();
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = float((i * 7 + i / 5) % 5);
    return v;
}

std::vector<Input> inputs() {
    std::vector<Input> in;
    in.push_back({"nut", read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/nut.nhdr").volume,
                  127.5});
    in.push_back({"random", read_volume("gen:random:20:seed=3").volume, 0.5});
    in.push_back({"ties", tie_field(), 2.0});
    return in;
}

// Every method and every combination of its options, against its own call.
TEST(Extract, EveryMethodAndOptionGivesThePerMethodMeshBitForBit) {
    int meshes = 0;
    for (const Input& in : inputs()) {
        const VolumeView v = in.volume.view();
        // Every option combination in parallel; the sequential policy on the
        // defaults (its meshes equal the parallel ones, dual_contour_test).
        for (ExecutionPolicy policy : {ExecutionPolicy::Parallel, ExecutionPolicy::Sequential}) {
            const bool all = policy == ExecutionPolicy::Parallel;
            const MarchingCubesResult mc = marching_cubes(v, {in.iso, policy});
            const ExtractResult e = extract(
                v, {.isovalue = in.iso, .method = Method::MarchingCubes, .policy = policy});
            expect_same(e.mesh, mc.mesh, in.name + " mc");
            ++meshes;
            for (PlacementMode placement : {PlacementMode::Projected, PlacementMode::Diagonal})
                for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads})
                    for (bool close : {false, true})
                        for (bool embedded : {true, false}) {
                            if (!all && (placement != PlacementMode::Projected ||
                                         faces != FaceKind::Triangles || close || !embedded))
                                continue;
                            const std::string what =
                                in.name + (placement == PlacementMode::Diagonal ? " diagonal" : " projected") +
                                (faces == FaceKind::Quads ? " quads" : " triangles") +
                                (close ? " closed" : " open") + (embedded ? " embedded" : " plain");
                            // The same options on each Params struct (they share
                            // the field names).
                            const auto with = [&](auto p) {
                                p.isovalue = in.iso;
                                p.placement = placement;
                                p.faces = faces;
                                p.close_boundary = close;
                                p.embedded = embedded;
                                p.policy = policy;
                                return p;
                            };
                            ExtractParams dual = with(ExtractParams{});
                            dual.method = Method::Dual;
                            expect_same(extract(v, dual).mesh,
                                        dual_contour(v, with(DualContourParams{})).mesh, what);
                            // The adaptive mesher at one tolerance per combination
                            // (its full sweep is in the adaptive suites).
                            AdaptiveContourParams ap = with(AdaptiveContourParams{});
                            ap.tolerance = close ? 1.0 : 0.5;
                            ExtractParams adaptive = with(ExtractParams{});
                            adaptive.method = Method::Adaptive;
                            adaptive.tolerance = ap.tolerance;
                            expect_same(extract(v, adaptive).mesh, adaptive_contour(v, ap).mesh,
                                        what + " adaptive");
                            meshes += 2;
                        }
        }
    }
    RecordProperty("meshes", meshes);
}

TEST(Extract, DefaultCallIsTheEmbeddedProjectedTriangleDualMesh) {
    const Volume vol = read_volume("gen:torus:40").volume;
    const ExtractResult e = extract(vol.view(), {.isovalue = 0.0});
    expect_same(e.mesh, dual_contour(vol.view(), {.isovalue = 0.0}).mesh, "default");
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

TEST(Extract, ThreadCountsGiveTheSameMesh) {
    const Volume vol = read_volume("gen:gyroid:48").volume;
    for (Method m : {Method::Dual, Method::Adaptive, Method::MarchingCubes}) {
        const ExtractResult all = extract(vol.view(), {.isovalue = 0.0, .method = m});
        for (int threads : {1, 2}) {
            const ExtractResult t =
                extract(vol.view(), {.isovalue = 0.0, .method = m, .threads = threads});
            expect_same(t.mesh, all.mesh, "threads " + std::to_string(threads));
        }
    }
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
        expect_same(r.mesh, extract(vol.view(), {.isovalue = iso}).mesh,
                    "iso " + std::to_string(iso));
        ws.recycle(std::move(r));
    }
    EXPECT_GT(ws.capacity_bytes(), 0u);
}

}  // namespace
}  // namespace isoray
