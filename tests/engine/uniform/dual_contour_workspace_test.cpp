// DualContourWorkspace: a call that reuses buffers from earlier calls gives
// the mesh a plain call gives, bit for bit, and really reuses them.

#include "engine/uniform/dual_contour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "octree/parallel.h"
#include "tests/support/dual_checks.h"

namespace isoray {
namespace {

struct Case {
    std::string spec;
    DualContourParams params;
    bool suggested_isovalue = false;  //!< the file's, not params.isovalue
};

// Inputs of every size order (a case after a larger one finds buffers
// holding the larger one's data), both face kinds, padding,
// ties, both placements, random fields and a real volume.
std::vector<Case> cases() {
    std::vector<Case> out;
    const auto add = [&](std::string spec, double iso, DualContourParams p) {
        p.isovalue = iso;
        out.push_back({std::move(spec), p, false});
    };
    add("gen:gyroid:40", 0.0, {});
    add("gen:sphere:24", 0.0, {.faces = FaceKind::Quads});
    add("gen:random:12:seed=7:border=1", 0.5, {});
    add("gen:gyroid:33", 0.1, {.close_boundary = true});
    add("gen:random:9:seed=3:border=1:levels=4", 0.5,
        {.placement = PlacementMode::Diagonal});
    add("gen:torus:48", 0.0, {.faces = FaceKind::Quads});
    out.push_back({test::shared("nut.nhdr").string(), {}, true});
    add("gen:random:16:seed=11", 0.5,
        {.close_boundary = true, .policy = ExecutionPolicy::Sequential});
    add("gen:random:6:seed=5:border=1:levels=8", 0.5, {});
    add("gen:tangle:40", 0.0, {.faces = FaceKind::Quads});
    return out;
}

void expect_same_result(const DualContourResult& a, const DualContourResult& b) {
    EXPECT_TRUE(a.mesh == b.mesh);
    EXPECT_EQ(a.stats.active_cells, b.stats.active_cells);
    EXPECT_EQ(a.stats.vertices, b.stats.vertices);
    EXPECT_EQ(a.stats.triangles, b.stats.triangles);
    EXPECT_EQ(a.stats.quads, b.stats.quads);
    EXPECT_EQ(a.stats.tie_vertices, b.stats.tie_vertices);
    EXPECT_EQ(a.stats.welded_vertices, b.stats.welded_vertices);
    EXPECT_EQ(a.stats.dropped_faces, b.stats.dropped_faces);
    EXPECT_EQ(a.stats.boundary_vertices, b.stats.boundary_vertices);
}

TEST(DualContourWorkspace, ResultsEqualPlainCallsWhateverRanBefore) {
    const std::vector<Case> all = cases();
    std::vector<LoadedVolume> volumes;
    std::vector<DualContourResult> plain;
    std::vector<DualContourParams> params;
    for (const Case& c : all) {
        volumes.push_back(read_volume(c.spec));
        params.push_back(c.params);
        if (c.suggested_isovalue) {
            ASSERT_TRUE(volumes.back().suggested_isovalue.has_value());
            params.back().isovalue = *volumes.back().suggested_isovalue;
        }
        plain.push_back(dual_contour(volumes.back().volume.view(), params.back()));
    }
    // Forwards, then backwards, with the results handed back (or not, for
    // every third call) so that each call meets buffers of other inputs;
    // the second thread count runs on buffers filled by the first.
    DualContourWorkspace workspace;
    int call = 0;
    for (int threads : {2, 1})
        for (int pass = 0; pass < 2; ++pass)
            for (std::size_t n = 0; n < all.size(); ++n) {
                const std::size_t i = pass == 0 ? n : all.size() - 1 - n;
                SCOPED_TRACE(all[i].spec + ", threads " +
                             std::to_string(threads) + ", pass " +
                             std::to_string(pass));
                const ThreadLimit limit(threads);
                DualContourResult r = dual_contour(volumes[i].volume.view(),
                                                   params[i], workspace);
                expect_same_result(r, plain[i]);
                if (++call % 3 != 0) workspace.recycle(std::move(r));
                if (HasFailure()) return;
            }
    EXPECT_GT(workspace.capacity_bytes(), 0u);
}

TEST(DualContourWorkspace, RecycledBuffersBackTheNextMesh) {
    const GeneratedVolume g = generate_volume("gen:gyroid:40");
    const VolumeView v = g.volume.view();
    for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads}) {
        SCOPED_TRACE(faces == FaceKind::Triangles ? "triangles" : "quads");
        const DualContourParams p{.isovalue = 0.0, .faces = faces};
        DualContourWorkspace workspace;
        DualContourResult first = dual_contour(v, p, workspace);
        ASSERT_GT(first.mesh.face_count(), 1000u);
        const DualContourResult reference = first;
        const void* points = first.mesh.points_world.data();
        const void* polygons = faces == FaceKind::Triangles
                                   ? static_cast<const void*>(first.mesh.triangles.data())
                                   : static_cast<const void*>(first.mesh.quads.data());
        workspace.recycle(std::move(first));
        EXPECT_EQ(first.mesh.face_count(), 0u);
        EXPECT_TRUE(first.mesh.points_world.empty());
        const std::size_t held = workspace.capacity_bytes();
        // The mesh, the active cells and the sign bits at least.
        EXPECT_GT(held, reference.mesh.points_world.size() * sizeof(Eigen::Vector3d) +
                            reference.stats.active_cells * 8);

        DualContourResult second = dual_contour(v, p, workspace);
        expect_same_result(second, reference);
        EXPECT_EQ(second.mesh.points_world.data(), points);
        EXPECT_EQ(faces == FaceKind::Triangles
                      ? static_cast<const void*>(second.mesh.triangles.data())
                      : static_cast<const void*>(second.mesh.quads.data()),
                  polygons);
        workspace.recycle(std::move(second));
        // The same input needs no buffer larger than the first call's.
        EXPECT_EQ(workspace.capacity_bytes(), held);
        workspace.release();
        EXPECT_EQ(workspace.capacity_bytes(), 0u);
        // A released workspace works like a new one.
        expect_same_result(dual_contour(v, p, workspace), reference);
    }
}

TEST(DualContourWorkspace, BadInputIsRejectedAndTheWorkspaceStillWorks) {
    DualContourWorkspace workspace;
    const GeneratedVolume g = generate_volume("gen:sphere:24");
    (void)dual_contour(g.volume.view(), {}, workspace);
    Volume flat(VolumeGeometry{.dims = {5, 5, 1}}, DType::Float32);
    EXPECT_THROW(dual_contour(flat.view(), {}, workspace), InvalidInput);
    EXPECT_THROW(
        dual_contour(g.volume.view(), {.isovalue = std::nan("")}, workspace),
        InvalidInput);
    expect_same_result(dual_contour(g.volume.view(), {}, workspace),
                       dual_contour(g.volume.view(), {}));
}

}  // namespace
}  // namespace isoray
