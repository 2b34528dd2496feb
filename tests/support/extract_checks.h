#pragma once
// The extract suites' comparisons: isoray::extract against the per-method
// calls it stands for, bit for bit, over every method and option and over
// thread counts (extract_test.cpp on small inputs, extract_slow_test.cpp on
// the larger ones).

#include <gtest/gtest.h>

#include <string>

#include "engine/extract.h"

namespace isoray::test {

inline void expect_same_mesh(const IndexedMesh& a, const IndexedMesh& b, const std::string& what) {
    ASSERT_EQ(a.points_world.size(), b.points_world.size()) << what;
    ASSERT_EQ(a.triangles, b.triangles) << what;
    ASSERT_EQ(a.quads, b.quads) << what;
    for (std::size_t i = 0; i < a.points_world.size(); ++i)
        ASSERT_EQ(a.points_world[i], b.points_world[i]) << what << " vertex " << i;
}

struct ExtractInput {
    std::string name;
    Volume volume;
    double iso;
};

// A quantised field: integers 0–4 from a fixed pattern, iso 2, so samples
// at iso (ties) are everywhere.
inline Volume tie_field() {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(9, 8, 7);
    Volume v(g, DType::Float32);
    auto s = v.samples<float>();
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = float((i * 7 + i / 5) % 5);
    return v;
}

// Every method and every combination of its options on `in`, against its
// own call; returns the number of meshes compared.
inline int expect_every_method_and_option_is_the_per_method_mesh(const ExtractInput& in) {
    int meshes = 0;
    const VolumeView v = in.volume.view();
    // Every option combination in parallel; the sequential policy on the
    // defaults (its meshes equal the parallel ones, dual_contour_test).
    for (ExecutionPolicy policy : {ExecutionPolicy::Parallel, ExecutionPolicy::Sequential}) {
        const bool all = policy == ExecutionPolicy::Parallel;
        const MarchingCubesResult mc = marching_cubes(v, {in.iso, policy});
        const ExtractResult e =
            extract(v, {.isovalue = in.iso, .method = Method::MarchingCubes, .policy = policy});
        expect_same_mesh(e.mesh, mc.mesh, in.name + " mc");
        ++meshes;
        for (PlacementMode placement : {PlacementMode::Projected, PlacementMode::Diagonal})
            for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads})
                for (bool close : {false, true})
                    for (bool embedded : {true, false}) {
                        if (!all && (placement != PlacementMode::Projected ||
                                     faces != FaceKind::Triangles || close || !embedded))
                            continue;
                        const std::string what =
                            in.name +
                            (placement == PlacementMode::Diagonal ? " diagonal" : " projected") +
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
                        expect_same_mesh(extract(v, dual).mesh,
                                         dual_contour(v, with(DualContourParams{})).mesh, what);
                        // The adaptive mesher at one tolerance per combination
                        // (its full sweep is in the adaptive suites).
                        AdaptiveContourParams ap = with(AdaptiveContourParams{});
                        ap.tolerance = close ? 1.0 : 0.5;
                        ExtractParams adaptive = with(ExtractParams{});
                        adaptive.method = Method::Adaptive;
                        adaptive.tolerance = ap.tolerance;
                        expect_same_mesh(extract(v, adaptive).mesh, adaptive_contour(v, ap).mesh,
                                         what + " adaptive");
                        meshes += 2;
                    }
    }
    return meshes;
}

// Every method at 1 and 2 threads gives the mesh of the default (all
// threads) call.
inline void expect_thread_counts_give_the_same_mesh(const Volume& vol, double iso) {
    for (Method m : {Method::Dual, Method::Adaptive, Method::MarchingCubes}) {
        const ExtractResult all = extract(vol.view(), {.isovalue = iso, .method = m});
        for (int threads : {1, 2}) {
            const ExtractResult t =
                extract(vol.view(), {.isovalue = iso, .method = m, .threads = threads});
            expect_same_mesh(t.mesh, all.mesh, "threads " + std::to_string(threads));
        }
    }
}

}  // namespace isoray::test
