// remove_small_components (--min-feature): which components go, by sizes
// known from the field (a sphere of radius r spans 2r) and by the test's own
// component labelling, and that everything else stays bit for bit.

#include "engine/mesh/remove_small_components.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/io/read_volume.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/mesh_checks.h"

namespace isoray {
namespace {

// 48³ samples, spacing 1: a sphere of radius 12 about (16, 24, 24) and one
// of radius `small` about (38, 24, 24), as max of the two signed fields.
Volume two_spheres(double small) {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i::Constant(48);
    Volume v(g, DType::Float64);
    auto s = v.samples<double>();
    for (int k = 0; k < 48; ++k)
        for (int j = 0; j < 48; ++j)
            for (int i = 0; i < 48; ++i) {
                const Eigen::Vector3d p(i, j, k);
                const double a = 12 - (p - Eigen::Vector3d(16, 24, 24)).norm();
                const double b = small - (p - Eigen::Vector3d(38, 24, 24)).norm();
                s[v.view().index(i, j, k)] = std::max(a, b);
            }
    return v;
}

// Each component's largest bounding-box side (index space = world here,
// or after `to_voxels`), by a labelling of the test's own.
std::vector<double> component_sizes(const IndexedMesh& m, const VolumeGeometry& g) {
    std::vector<std::uint32_t> parent(m.points_world.size());
    for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    const auto find = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (const auto& f : test::faces_of(m))
        for (const auto v : f) parent[find(v)] = find(f[0]);
    std::map<std::uint32_t, std::pair<Eigen::Vector3d, Eigen::Vector3d>> box;
    for (const auto& f : test::faces_of(m))
        for (const auto v : f) {
            const Eigen::Vector3d p =
                (m.points_world[v] - g.origin_world).cwiseQuotient(g.spacing_world);
            auto [it, fresh] = box.try_emplace(find(v), p, p);
            it->second.first = it->second.first.cwiseMin(p);
            it->second.second = it->second.second.cwiseMax(p);
        }
    std::vector<double> out;
    for (const auto& [root, b] : box) out.push_back((b.second - b.first).maxCoeff());
    return out;
}

std::set<std::array<std::array<double, 3>, 3>> triangles_by_position(const IndexedMesh& m) {
    std::set<std::array<std::array<double, 3>, 3>> out;
    for (const auto& t : m.triangles) {
        std::array<std::array<double, 3>, 3> k{};
        for (int i = 0; i < 3; ++i) {
            const auto& p = m.points_world[t[std::size_t(i)]];
            k[std::size_t(i)] = {p.x(), p.y(), p.z()};
        }
        out.insert(k);
    }
    return out;
}

TEST(RemoveSmallComponents, TheSmallSphereGoesAndTheLargeStaysBitForBit) {
    const Volume v = two_spheres(2.5);  // spans about 5 voxels; the other 24
    const IndexedMesh both = dual_contour(v.view(), {}).mesh;
    ASSERT_EQ(test::connected_components(both), 2u);
    const RemoveSmallComponentsResult r =
        remove_small_components(v.geometry(), both, {.min_size = 8});
    EXPECT_EQ(r.stats.components, 2u);
    EXPECT_EQ(r.stats.removed_components, 1u);
    EXPECT_EQ(test::connected_components(r.mesh), 1u);
    EXPECT_TRUE(test::is_closed(r.mesh));
    EXPECT_EQ(test::euler_characteristic(r.mesh), 2);
    EXPECT_EQ(r.stats.removed_faces, both.triangles.size() - r.mesh.triangles.size());
    // The kept faces are the input's faces of the large sphere, unchanged.
    const auto kept = triangles_by_position(r.mesh);
    std::size_t large = 0;
    for (const auto& t : triangles_by_position(both)) {
        const bool in_large = t[0][0] < 30;
        large += in_large;
        EXPECT_EQ(kept.count(t), in_large ? 1u : 0u);
    }
    EXPECT_EQ(kept.size(), large);
}

TEST(RemoveSmallComponents, SizeIsTheLargestSideOfTheBoundingBoxInVoxels) {
    const Volume v = two_spheres(2.5);
    const IndexedMesh both = dual_contour(v.view(), {}).mesh;
    const std::vector<double> sizes = component_sizes(both, v.geometry());
    ASSERT_EQ(sizes.size(), 2u);
    const double small = std::min(sizes[0], sizes[1]);
    EXPECT_NEAR(small, 5.0, 1.0);  // the small sphere's diameter
    EXPECT_EQ(remove_small_components(v.geometry(), both, {.min_size = small}).stats
                  .removed_components,
              0u);
    EXPECT_EQ(remove_small_components(v.geometry(), both, {.min_size = small + 1e-9}).stats
                  .removed_components,
              1u);
    // In voxels, not world units: the same mesh at spacing 0.5 has the
    // same sizes.
    VolumeGeometry half = v.geometry();
    half.spacing_world = Eigen::Vector3d::Constant(0.5);
    IndexedMesh scaled = both;
    for (auto& p : scaled.points_world) p *= 0.5;
    EXPECT_EQ(remove_small_components(half, scaled, {.min_size = small + 1e-9}).stats
                  .removed_components,
              1u);
}

TEST(RemoveSmallComponents, ComponentsOpenOnTheBoxStay) {
    const Volume v = generate_volume("gen:gyroid:24").volume;
    const IndexedMesh m = dual_contour(v.view(), {}).mesh;
    ASSERT_GT(test::boundary_edge_count(m), 0u);
    const RemoveSmallComponentsResult r =
        remove_small_components(v.geometry(), m, {.min_size = 1000});
    EXPECT_EQ(r.stats.removed_components, 0u);
    EXPECT_EQ(r.mesh, m);
}

TEST(RemoveSmallComponents, EveryClosedComponentLeftIsAtLeastTheSizeOnNoisyAndTieFields) {
    for (const std::string spec : {"gen:random:16:seed=3:border=1",
                                   "gen:random:16:seed=5:levels=4:border=1"}) {
        SCOPED_TRACE(spec);
        const Volume v = generate_volume(spec).volume;
        const IndexedMesh m = dual_contour(v.view(), {.isovalue = 0.5}).mesh;
        const std::vector<double> before = component_sizes(m, v.geometry());
        for (const double size : {1.0, 2.5, 4.0}) {
            const RemoveSmallComponentsResult r =
                remove_small_components(v.geometry(), m, {.min_size = size});
            std::size_t small = 0;
            for (const double s : before) small += s < size;
            EXPECT_EQ(r.stats.components, before.size());
            EXPECT_EQ(r.stats.removed_components, small);  // all closed (border=1)
            const std::vector<double> after = component_sizes(r.mesh, v.geometry());
            EXPECT_EQ(after.size(), before.size() - small);
            for (const double s : after) EXPECT_GE(s, size);
            EXPECT_TRUE(test::is_closed(r.mesh));
            EXPECT_TRUE(test::is_two_manifold(r.mesh));
        }
    }
}

TEST(RemoveSmallComponents, ZeroSizeOrEmptyMeshChangesNothing) {
    const Volume v = two_spheres(2.5);
    const IndexedMesh m = dual_contour(v.view(), {}).mesh;
    EXPECT_EQ(remove_small_components(v.geometry(), m, {.min_size = 0}).mesh, m);
    EXPECT_EQ(remove_small_components(v.geometry(), {}, {.min_size = 5}).mesh, IndexedMesh{});
}

TEST(RemoveSmallComponents, BadSizeOrVertexIndexIsInvalidInput) {
    const Volume v = two_spheres(2.5);
    const IndexedMesh m = dual_contour(v.view(), {}).mesh;
    for (const double size : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()})
        EXPECT_THROW(remove_small_components(v.geometry(), m, {.min_size = size}), InvalidInput);
    IndexedMesh bad = m;
    bad.quads.push_back({0, 1, 2, std::uint32_t(m.points_world.size())});
    EXPECT_THROW(remove_small_components(v.geometry(), bad, {.min_size = 1}), InvalidInput);
}

}  // namespace
}  // namespace isoray
