// Adaptive octree dual contouring: closed 2-manifolds with the uniform
// mesh's topology, exact coarse vertices inside their leaves, two-sided
// distance within the tolerance, no cracks across any mix of levels.

#include "engine/adaptive/adaptive_contour.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>

#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "engine/quality/score_quality.h"
#include "octree/dual_traversal.h"
#include "octree/parallel.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/volume_helpers.h"

namespace isoray {
namespace {

using test::expect_clean_closed;

// Embedded (the default) or plain, the adaptive mesh and the uniform one
// it coarsens.
AdaptiveContourResult adaptive(const VolumeView& v, double iso, double tol,
                               bool close = false,
                               FaceKind faces = FaceKind::Triangles,
                               bool embedded = true) {
    return adaptive_contour(v, {.isovalue = iso,
                                .tolerance = tol,
                                .faces = faces,
                                .close_boundary = close,
                                .embedded = embedded});
}

DualContourResult uniform(const VolumeView& v, double iso, bool close = false,
                          FaceKind faces = FaceKind::Triangles,
                          bool embedded = true) {
    return dual_contour(v, {.isovalue = iso,
                            .faces = faces,
                            .close_boundary = close,
                            .embedded = embedded});
}

// Triangles as a multiset, each rotated to start at its smallest vertex:
// the same faces whatever order they were written in.
std::multiset<std::array<std::uint32_t, 3>> triangle_set(const IndexedMesh& m) {
    std::multiset<std::array<std::uint32_t, 3>> out;
    for (auto t : m.triangles) {
        std::rotate(t.begin(), std::min_element(t.begin(), t.end()), t.end());
        out.insert(t);
    }
    return out;
}

using test::expect_same_topology_as_uniform;

// Plain: bit for bit. Embedded: bit for bit in quads; in triangles the same
// points and triangles (the uniform mesher writes its diamonds' triangles
// last, in diamond order; the adaptive one writes those split along their
// chord in the fine mesh's order).
TEST(AdaptiveContour, ZeroToleranceIsTheUniformMesh) {
    for (const char* spec :
         {"gen:sphere:48", "gen:torus:40", "gen:gyroid:24",
          "gen:random:12:seed=3:border=1", "gen:random:10:seed=9"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        for (bool embedded : {false, true})
            for (bool close : {false, true})
                for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads}) {
                    SCOPED_TRACE(std::to_string(embedded) + std::to_string(close) +
                                 std::to_string(int(faces)));
                    const IndexedMesh u = uniform(v, g.default_isovalue, close,
                                                  faces, embedded).mesh;
                    const AdaptiveContourResult a = adaptive(
                        v, g.default_isovalue, 0.0, close, faces, embedded);
                    EXPECT_EQ(a.stats.coarse_vertices, 0u);
                    if (!embedded || faces == FaceKind::Quads) {
                        EXPECT_TRUE(a.mesh == u);
                        continue;
                    }
                    EXPECT_EQ(a.mesh.points_world, u.points_world);
                    EXPECT_TRUE(a.mesh.quads.empty());
                    EXPECT_TRUE(triangle_set(a.mesh) == triangle_set(u));
                }
    }
}

// Small sizes: this suite also runs under the sanitizers (Debug, ~20×
// slower); adaptive_contour_slow_test.cpp repeats both topology tests at
// larger sizes, more tolerances and more seeds.
TEST(AdaptiveContour, AnalyticFieldsKeepUniformTopologyAtEveryTolerance) {
    for (const char* spec : {"gen:sphere:32", "gen:torus:32",
                             "gen:marschner-lobb:25", "gen:gyroid:24",
                             "gen:tangle:24", "gen:spheres:32"}) {
        const GeneratedVolume g = generate_volume(spec);
        for (double tol : {0.1, 2.0})
            for (bool close : {false, true}) {
                SCOPED_TRACE(std::string(spec) + " tol " + std::to_string(tol) +
                             (close ? " closed" : " open"));
                expect_same_topology_as_uniform(g.volume.view(),
                                                g.default_isovalue, tol,
                                                close);
                if (HasFailure()) return;
            }
    }
}

TEST(AdaptiveContour, RandomFieldsKeepUniformTopology) {
    // Raw noise (nothing coarsens, every rule is exercised at its limit)
    // and up-sampled noise (random topology with large smooth regions).
    for (int seed = 1; seed <= 6; ++seed) {
        const int m = 5 + seed % 3;
        SCOPED_TRACE(seed);
        const Volume smooth = test::upsampled_random(m, 2 + seed % 3, seed);
        for (double tol : {0.25, 1.0, 4.0}) {
            expect_same_topology_as_uniform(smooth.view(), 0.5, tol, false);
            expect_same_topology_as_uniform(smooth.view(), 0.5, tol, true);
        }
        const GeneratedVolume raw = generate_volume(
            "gen:random:" + std::to_string(6 + seed % 9) +
            ":seed=" + std::to_string(seed));
        expect_same_topology_as_uniform(raw.volume.view(), 0.5, 1.0, true);
        // Quantised noise: many samples equal the isovalue (ties).
        const GeneratedVolume ties = generate_volume(
            "gen:random:" + std::to_string(6 + seed % 9) + ":seed=" +
            std::to_string(seed) + ":levels=4:border=1");
        expect_same_topology_as_uniform(ties.volume.view(), 0.5, 1.0, false);
        if (HasFailure()) return;
    }
}

// Every vertex of `a` is on the trilinear surface of `v` and inside its
// leaf; returns how many are in coarse leaves.
std::size_t expect_exact_and_in_leaf(const VolumeView& v, double iso,
                                     const AdaptiveContourResult& a) {
    std::size_t coarse = 0;
    for (std::size_t i = 0; i < a.mesh.points_world.size(); ++i) {
        EXPECT_LE(test::voxel_distance_to_surface(v, iso, a.mesh.points_world[i]),
                  1e-9);
        if (a.vertex_leaf[i] == kNoLeaf) continue;  // a box crossing
        const octree::CellKey leaf = a.tree.leaves()[a.vertex_leaf[i]];
        const Eigen::Vector3d p = test::in_voxels(
            IndexedMesh{{a.mesh.points_world[i]}, {}, {}}, v).points_world[0];
        const octree::IndexBox box = octree::box_finest(leaf, a.tree.depth());
        for (int ax = 0; ax < 3; ++ax) {
            EXPECT_GE(p[ax], double(box.min[std::size_t(ax)]) + a.lo);
            EXPECT_LE(p[ax], double(box.max[std::size_t(ax)]) + a.lo);
        }
        coarse += leaf.level < a.tree.depth();
    }
    return coarse;
}

TEST(AdaptiveContour, CoarseVerticesAreExactAndInsideTheirLeaf) {
    for (const char* spec : {"gen:sphere:64", "gen:torus:64",
                             "gen:marschner-lobb:41"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        for (PlacementMode mode : {PlacementMode::Projected, PlacementMode::Diagonal}) {
        SCOPED_TRACE(int(mode));
        const AdaptiveContourResult a = adaptive_contour(
            v, {.isovalue = g.default_isovalue, .tolerance = 1.0, .placement = mode});
        ASSERT_GT(a.stats.coarse_vertices, 0u);
        EXPECT_EQ(expect_exact_and_in_leaf(v, g.default_isovalue, a),
                  a.stats.coarse_vertices);
        EXPECT_EQ(a.stats.vertex_fallbacks, 0u);
        }
    }
}

// Where folds take further rounds, the leaves split for them get points of
// their own and the leaves that stayed keep theirs: every vertex is still
// exact and inside its (final) leaf, and no fold is left. Inputs where
// folded leaves have coarse children (a stale point would land outside
// them).
TEST(AdaptiveContour, FoldRoundsLeaveEveryVertexExactAndInItsLeaf) {
    for (const auto& [spec, embedded] :
         {std::pair{"gen:spheres:64", true}, std::pair{"gen:tangle:56", true},
          std::pair{"gen:spheres:64", false}, std::pair{"gen:torus:96", false}}) {
        SCOPED_TRACE(std::string(spec) + (embedded ? " embedded" : " plain"));
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        const AdaptiveContourResult a = adaptive_contour(
            v, {.isovalue = g.default_isovalue, .tolerance = 2.0,
                .embedded = embedded});
        EXPECT_GE(a.stats.rounds, 2);
        EXPECT_GT(a.stats.refined_folds, 0u);
        EXPECT_EQ(a.stats.folded_leaves, 0u);
        EXPECT_EQ(expect_exact_and_in_leaf(v, g.default_isovalue, a),
                  a.stats.coarse_vertices);
    }
}

// The full table (five volumes, four tolerances) is in
// adaptive_contour_slow_test.cpp.
TEST(AdaptiveContour, TwoSidedDistanceStaysWithinTolerance) {
    // Small sizes: under the sanitizers this test dominates the suite.
    for (const auto& [spec, tol] : {std::pair{"gen:sphere:32", 1.0},
                                    std::pair{"gen:torus:32", 1.0},
                                    std::pair{"gen:marschner-lobb:25", 0.25}}) {
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        const IndexedMesh u = uniform(v, g.default_isovalue, true).mesh;
        {
            SCOPED_TRACE(std::string(spec) + " tol " + std::to_string(tol));
            const AdaptiveContourResult a =
                adaptive(v, g.default_isovalue, tol, true);
            ASSERT_GT(a.stats.coarse_vertices, 10u);
            const test::TwoSided d = test::two_sided_distance(
                v, g.default_isovalue, true, u, a.mesh);
            EXPECT_LE(d.fine_to_adaptive, tol);
            EXPECT_LE(d.adaptive_to_surface, tol);
        }
    }
}

TEST(AdaptiveContour, SphereFacesStayNearTheAnalyticSphere) {
    // Against the analytic surface itself rather than the uniform mesh:
    // |‖p − c‖ − r| in voxels, minus what the trilinear interpolant itself
    // deviates (measured on the uniform mesh's exact vertices).
    const GeneratedVolume g = generate_volume("gen:sphere:96");
    const VolumeView v = g.volume.view();
    const double voxel = v.geometry.spacing_world.x(), radius = 0.8;
    const auto analytic = [&](const Eigen::Vector3d& p) {
        return std::abs(p.norm() - radius) / voxel;
    };
    double interpolant = 0;
    for (const auto& p : uniform(v, 0.0).mesh.points_world)
        interpolant = std::max(interpolant, analytic(p));
    for (double tol : {0.25, 1.0}) {
        const AdaptiveContourResult a = adaptive(v, 0.0, tol);
        double worst = 0;
        for (const auto& p : test::face_samples(a.mesh, 4))
            worst = std::max(worst, analytic(p));
        EXPECT_LE(worst, tol + interpolant) << tol;
        EXPECT_LT(interpolant, 0.01);
    }
}

// Projected placement keeps coarse vertices in the middle of their patch:
// no folded or crossing faces where the uniform mesh has none.
TEST(AdaptiveContour, ProjectedMeshesDoNotSelfIntersect) {
    const LoadedVolume nut = read_volume(test::shared("nut.nhdr").string(), {});
    const GeneratedVolume torus = generate_volume("gen:torus:64");
    for (const auto& [view, iso] :
         {std::pair{nut.volume.view(), nut.suggested_isovalue.value()},
          std::pair{torus.volume.view(), 0.0}})
        for (double tol : {0.25, 1.0}) {
            SCOPED_TRACE(tol);
            const AdaptiveContourResult a = adaptive(view, iso, tol, true);
            ASSERT_GT(a.stats.coarse_vertices, 0u);
            EXPECT_EQ(a.stats.folded_leaves, 0u);
            EXPECT_EQ(score_quality(a.mesh).self_intersections.intersecting_face_pairs,
                      0u);
        }
}

// A sphere of radius 19 voxels is flat enough for a 4× reduction at 1
// (the 38-voxel one is in adaptive_contour_slow_test.cpp).
TEST(AdaptiveContour, FewerTrianglesAsToleranceGrows) {
    const GeneratedVolume g = generate_volume("gen:sphere:48");
    test::expect_fewer_triangles_as_tolerance_grows(g.volume.view(), 0.0);
}

// Every polygon of the plain adaptive mesh is one crossing of the fine field with
// a minimal edge of the octree, made of the distinct leaves around that edge
// (checked on the sphere, whose leaves all have one vertex).
TEST(AdaptiveContour, PolygonsAreTheCrossingsOfTheMinimalEdges) {
    const GeneratedVolume g = generate_volume("gen:sphere:64");
    const VolumeView v = g.volume.view();
    const AdaptiveContourResult a =
        adaptive(v, 0.0, 0.5, false, FaceKind::Quads, false);
    ASSERT_GT(a.stats.coarse_vertices, 100u);
    std::multiset<std::vector<std::uint32_t>> from_mesh, from_edges;
    const auto add_face = [&](const std::uint32_t* f, int n) {
        std::vector<std::uint32_t> leaves;
        for (int i = 0; i < n; ++i) leaves.push_back(a.vertex_leaf[f[i]]);
        std::sort(leaves.begin(), leaves.end());
        from_mesh.insert(leaves);
    };
    for (const auto& t : a.mesh.triangles) add_face(t.data(), 3);
    for (const auto& q : a.mesh.quads) add_face(q.data(), 4);
    octree::for_each_minimal_edge(a.tree, [&](const octree::MinimalEdge& e) {
        if (e.is_boundary()) return;
        std::vector<std::uint32_t> leaves;
        for (const auto& l : e.leaves) leaves.push_back(l->index);
        std::sort(leaves.begin(), leaves.end());
        leaves.erase(std::unique(leaves.begin(), leaves.end()), leaves.end());
        // Leaves may stick out of the data box; so do their edges.
        for (int ax = 0; ax < 3; ++ax)
            if (e.end_finest()[std::size_t(ax)] >= std::uint32_t(v.dims()[ax]))
                return;
        octree::IndexXyz p = e.begin_finest;
        const auto positive = [&](const octree::IndexXyz& q) {
            return v.value(int(q[0]), int(q[1]), int(q[2])) >= 0.0;
        };
        bool prev = positive(p);
        for (std::uint32_t t = 0; t < e.length_finest; ++t) {
            ++p[std::size_t(e.axis)];
            const bool cur = positive(p);
            if (cur != prev) from_edges.insert(leaves);
            prev = cur;
        }
    });
    EXPECT_EQ(from_mesh.size(), from_edges.size());
    EXPECT_TRUE(from_mesh == from_edges);
}

// The plane z = 40.3 in 50³ samples (49 cells per axis), open at the box:
// cells touching the box's polygons stay finest, so the finest cells at
// x = 48 (and y = 48) border the coarse leaf [32, 48)³ of the flat plane,
// four levels apart, across faces the surface crosses. A crack there would
// show as boundary edges the uniform mesh does not have.
TEST(AdaptiveContour, LeavesThreeLevelsApartAcrossOneFaceLeaveNoCrack) {
    VolumeGeometry geo;
    geo.dims = Eigen::Vector3i::Constant(50);
    Volume vol(geo, DType::Float64);
    auto s = vol.samples<double>();
    for (int k = 0; k < 50; ++k)
        for (int j = 0; j < 50; ++j)
            for (int i = 0; i < 50; ++i)
                s[vol.view().index(i, j, k)] = 40.3 - k;
    const VolumeView v = vol.view();
    const AdaptiveContourResult a = adaptive(v, 0.0, 0.5);
    const DualContourResult u = uniform(v, 0.0);
    test::expect_clean(a.mesh);
    EXPECT_EQ(test::boundary_edge_count(a.mesh),
              test::boundary_edge_count(u.mesh));
    EXPECT_EQ(test::euler_characteristic(a.mesh), 1);
    EXPECT_EQ(test::connected_components(a.mesh), 1u);
    std::set<std::uint32_t> with_surface(a.vertex_leaf.begin(),
                                         a.vertex_leaf.end());
    int widest = 0;
    octree::for_each_minimal_face(a.tree, [&](const octree::MinimalFace& f) {
        if (f.is_boundary()) return;
        if (!with_surface.count(f.leaves[0]->index) ||
            !with_surface.count(f.leaves[1]->index))
            return;
        widest = std::max(widest, std::abs(int(a.tree.leaf(*f.leaves[0]).level) -
                                           int(a.tree.leaf(*f.leaves[1]).level)));
    });
    EXPECT_GE(widest, 3);
    EXPECT_LT(double(a.mesh.triangles.size()),
              0.2 * double(u.mesh.triangles.size()));
}

TEST(AdaptiveContour, RealVolumesKeepUniformTopology) {
    for (const char* name : {"nut.nhdr"}) {
        SCOPED_TRACE(name);
        const LoadedVolume lv = read_volume(test::shared(name).string(), {});
        const double iso = lv.suggested_isovalue.value();
        for (double tol : {0.25, 1.0})
            for (bool close : {false, true})
                expect_same_topology_as_uniform(lv.volume.view(), iso, tol,
                                                close);
    }
}

TEST(AdaptiveContour, OutputIsBitIdenticalForAnyThreadCount) {
    const GeneratedVolume g = generate_volume("gen:torus:64");
    const VolumeView v = g.volume.view();
    const auto run = [&](int threads) {
        const ThreadLimit limit(threads);
        return adaptive(v, 0.0, 0.5, true).mesh;
    };
    const IndexedMesh one = run(1);
    EXPECT_TRUE(one == run(2));
    EXPECT_TRUE(one == adaptive_contour(v, {.isovalue = 0.0,
                                            .tolerance = 0.5,
                                            .close_boundary = true,
                                            .policy = ExecutionPolicy::Sequential})
                           .mesh);
}

// A leaf-size limit (for meshing by bricks): no coarse leaf with surface is
// larger, the uniform mesh's topology is kept, a smaller limit never gives
// fewer triangles, and a limit the root meets changes nothing.
TEST(AdaptiveContour, MaxLeafCellsBoundsEveryCoarseLeaf) {
    std::vector<test::NamedVolume> in;
    for (const char* spec : {"gen:sphere:64", "gen:torus:64"}) {
        GeneratedVolume g = generate_volume(spec);
        in.push_back({spec, std::move(g.volume), g.default_isovalue});
    }
    in.push_back({"upsampled random", test::upsampled_random(6, 8, 5), 0.5});
    for (const auto& x : in) {
        SCOPED_TRACE(x.name);
        const VolumeView v = x.volume.view();
        const DualContourResult u =
            dual_contour(v, {.isovalue = x.iso, .close_boundary = true});
        std::size_t previous = std::numeric_limits<std::size_t>::max();
        for (int cap : {2, 4, 8, 16}) {
            SCOPED_TRACE(cap);
            const AdaptiveContourResult a = adaptive_contour(
                v, {.isovalue = x.iso, .tolerance = 2.0, .close_boundary = true,
                    .max_leaf_cells = cap});
            for (std::size_t i = 0; i < a.vertex_leaf.size(); ++i) {
                if (a.vertex_leaf[i] == kNoLeaf) continue;
                const octree::CellKey leaf = a.tree.leaves()[a.vertex_leaf[i]];
                EXPECT_LE(octree::size_finest(leaf, a.tree.depth()), std::uint32_t(cap));
            }
            EXPECT_TRUE(test::is_closed(a.mesh));
            EXPECT_TRUE(test::is_two_manifold(a.mesh));
            EXPECT_EQ(test::euler_characteristic(a.mesh), test::euler_characteristic(u.mesh));
            EXPECT_EQ(test::connected_components(a.mesh), test::connected_components(u.mesh));
            EXPECT_GT(a.stats.octree.too_large, 0u);
            EXPECT_LE(a.mesh.triangles.size(), previous);
            previous = a.mesh.triangles.size();
            if (HasFailure()) return;
        }
        const AdaptiveContourParams free{.isovalue = x.iso, .tolerance = 2.0,
                                         .close_boundary = true};
        AdaptiveContourParams root = free;
        root.max_leaf_cells = 1 << 20;
        EXPECT_TRUE(adaptive_contour(v, free).mesh == adaptive_contour(v, root).mesh);
    }
}

TEST(AdaptiveContour, BadInputIsRejected) {
    VolumeGeometry geo;
    geo.dims = {1, 4, 4};
    const Volume flat(geo, DType::Float32);
    EXPECT_THROW(adaptive(flat.view(), 0.0, 1.0), InvalidInput);
    const GeneratedVolume g = generate_volume("gen:sphere:8");
    EXPECT_THROW(adaptive(g.volume.view(), std::nan(""), 1.0), InvalidInput);
    EXPECT_THROW(adaptive(g.volume.view(), 0.0, std::nan("")), InvalidInput);
    EXPECT_THROW(adaptive(g.volume.view(), 0.0, -1.0), InvalidInput);
    EXPECT_THROW(adaptive_contour(g.volume.view(),
                                  {.isovalue = 0.0, .tolerance = 1.0, .max_leaf_cells = -1}),
                 InvalidInput);
}

}  // namespace
}  // namespace isoray
