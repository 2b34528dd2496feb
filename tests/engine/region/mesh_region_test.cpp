// Region meshing: the meshes of any partition of the grid into boxes of
// cells, stitched by vertex key, are exactly the whole grid's mesh
// (positions bit for bit, the same faces with the same orientation), for
// every option of the uniform mesher, on analytic, random, tie and real
// volumes.

#include "engine/region/mesh_region.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/read_volume.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/region_checks.h"
#include "tests/support/volume_helpers.h"

namespace isoray {
namespace {

using test::canonical;
using test::Canonical;
using test::random_partition;

using Input = test::NamedVolume;

// Analytic, random, tie (quantised, many samples at iso) and real volumes.
std::vector<Input> inputs() {
    std::vector<Input> in;
    for (const char* spec : {"gen:sphere:20", "gen:torus:24", "gen:gyroid:18",
                             "gen:random:9:seed=4", "gen:random:11:seed=2:levels=4:border=1",
                             "gen:random:10:seed=7:levels=3"}) {
        GeneratedVolume g = generate_volume(spec);
        const double iso = std::string(spec).find("random") != std::string::npos
                               ? 0.5
                               : g.default_isovalue;
        in.push_back({spec, std::move(g.volume), iso});
    }
    in.push_back({"upsampled random", test::upsampled_random(5, 4, 3), 0.5});
    LoadedVolume nut = read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/nut.nhdr");
    const ValueRange r = value_range(nut.volume.view());
    in.push_back({"nut", std::move(nut.volume), 0.5 * (r.min + r.max)});
    return in;
}

std::vector<DualContourParams> option_sets(double iso) {
    std::vector<DualContourParams> out;
    for (bool close : {false, true})
        for (bool embedded : {true, false})
            for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads})
                out.push_back({.isovalue = iso, .faces = faces, .close_boundary = close,
                               .embedded = embedded});
    out.push_back({.isovalue = iso, .placement = PlacementMode::Diagonal,
                   .close_boundary = true});
    return out;
}

std::string describe(const DualContourParams& p) {
    return std::string(p.close_boundary ? "closed" : "open") +
           (p.embedded ? " embedded" : " plain") +
           (p.faces == FaceKind::Quads ? " quads" : " triangles") +
           (p.placement == PlacementMode::Diagonal ? " diagonal" : "");
}

TEST(MeshRegion, WholeGridIsTheUniformMeshBitForBit) {
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeView v = in.volume.view();
        const VolumeSource source(v);
        for (const DualContourParams& p : option_sets(in.iso)) {
            SCOPED_TRACE(describe(p));
            const RegionMesh r = mesh_region(source, cell_grid(v.geometry, p.close_boundary), p);
            const DualContourResult d = dual_contour(v, p);
            EXPECT_EQ(r.mesh.points_world, d.mesh.points_world);
            EXPECT_EQ(r.mesh.triangles, d.mesh.triangles);
            EXPECT_EQ(r.mesh.quads, d.mesh.quads);
            std::vector<std::uint64_t> keys = r.vertex_key;
            std::sort(keys.begin(), keys.end());
            EXPECT_EQ(std::adjacent_find(keys.begin(), keys.end()), keys.end())
                << "vertex keys repeat";
            if (HasFailure()) return;
        }
    }
}

TEST(MeshRegion, RandomPartitionsStitchToTheWholeMesh) {
    std::mt19937 rng(20261221);
    std::size_t regions = 0;
    for (const Input& in : inputs()) {
        SCOPED_TRACE(in.name);
        const VolumeView v = in.volume.view();
        const VolumeSource source(v);
        for (const DualContourParams& p : option_sets(in.iso)) {
            SCOPED_TRACE(describe(p));
            const CellBox grid = cell_grid(v.geometry, p.close_boundary);
            const RegionMesh whole = mesh_region(source, grid, p);
            const Canonical expected = canonical(whole);
            for (int trial = 0; trial < 2; ++trial) {
                const std::vector<CellBox> boxes = random_partition(grid, 3, rng);
                std::vector<RegionMesh> parts;
                for (const CellBox& b : boxes) parts.push_back(mesh_region(source, b, p));
                regions += parts.size();
                const RegionMesh stitched = stitch_regions(parts);
                EXPECT_TRUE(canonical(stitched) == expected)
                    << boxes.size() << " boxes, trial " << trial;
                EXPECT_EQ(test::is_closed(stitched.mesh), test::is_closed(whole.mesh));
                // The overload that releases the regions as it reads them.
                const RegionMesh released = stitch_regions(std::move(parts));
                EXPECT_TRUE(released.mesh.points_world == stitched.mesh.points_world &&
                            released.mesh.triangles == stitched.mesh.triangles &&
                            released.mesh.quads == stitched.mesh.quads &&
                            released.vertex_key == stitched.vertex_key);
                EXPECT_TRUE(std::all_of(parts.begin(), parts.end(), [](const RegionMesh& r) {
                    return r.vertex_key.empty() && r.mesh.points_world.empty() &&
                           r.mesh.face_count() == 0;
                }));
                if (HasFailure()) return;
            }
        }
    }
    EXPECT_GT(regions, 300u);
}

// Every box of one-cell slabs: the thinnest regions, where every cell is
// next to a cut.
TEST(MeshRegion, OneCellSlabsStitchToTheWholeMesh) {
    const GeneratedVolume g = generate_volume("gen:random:8:seed=11:levels=3");
    const VolumeView v = g.volume.view();
    const VolumeSource source(v);
    for (const DualContourParams& p : option_sets(0.5)) {
        SCOPED_TRACE(describe(p));
        const CellBox grid = cell_grid(v.geometry, p.close_boundary);
        for (int axis = 0; axis < 3; ++axis) {
            std::vector<RegionMesh> parts;
            for (int s = grid.lo[axis]; s < grid.hi[axis]; ++s) {
                CellBox b = grid;
                b.lo[axis] = s;
                b.hi[axis] = s + 1;
                parts.push_back(mesh_region(source, b, p));
            }
            EXPECT_TRUE(canonical(stitch_regions(parts)) ==
                        canonical(mesh_region(source, grid, p)))
                << "axis " << axis;
        }
    }
}

TEST(MeshRegion, FieldSourceMeshesAsItsSampledVolume) {
    VolumeGeometry geo;
    geo.dims = {21, 17, 19};
    geo.origin_world = {-1.0, -0.8, -0.9};
    geo.spacing_world = {0.1, 0.1, 0.1};
    const auto sdf = [](const Eigen::Vector3d& p) { return p.norm() - 0.7; };
    const FieldSource field(geo, sdf);
    const Volume sampled = read_box(field, {Eigen::Vector3i::Zero(), geo.dims});
    const VolumeSource volume(sampled.view());
    const DualContourParams p{.isovalue = 0.0, .close_boundary = true};
    const CellBox box{{2, 3, 1}, {12, 9, 10}};
    const RegionMesh a = mesh_region(field, box, p);
    const RegionMesh b = mesh_region(volume, box, p);
    EXPECT_GT(a.mesh.triangles.size(), 0u);
    EXPECT_EQ(a.mesh.points_world, b.mesh.points_world);
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
    EXPECT_EQ(a.vertex_key, b.vertex_key);
    // Positions are world positions of the whole grid.
    for (const auto& q : a.mesh.points_world) EXPECT_NEAR(q.norm(), 0.7, 0.02);
}

TEST(MeshRegion, RegionsWithoutSurfaceAreEmptyMeshes) {
    const GeneratedVolume g = generate_volume("gen:sphere:32");
    const VolumeSource source(g.volume.view());
    const DualContourParams p{.isovalue = g.default_isovalue};
    // A corner box in the air, and an empty box.
    for (const CellBox& b : {CellBox{{0, 0, 0}, {4, 4, 4}}, CellBox{{5, 5, 5}, {5, 9, 9}}}) {
        const RegionMesh r = mesh_region(source, b, p);
        EXPECT_TRUE(r.mesh.points_world.empty());
        EXPECT_TRUE(r.mesh.triangles.empty() && r.mesh.quads.empty());
        EXPECT_TRUE(r.vertex_key.empty());
    }
}

TEST(MeshRegion, OutputIsBitIdenticalForAnyThreadCount) {
    const GeneratedVolume g = generate_volume("gen:gyroid:40");
    const VolumeSource source(g.volume.view());
    const CellBox box{{3, 5, 0}, {30, 39, 21}};
    DualContourParams p{.isovalue = g.default_isovalue, .close_boundary = true};
    p.policy = ExecutionPolicy::Sequential;
    const RegionMesh a = mesh_region(source, box, p);
    p.policy = ExecutionPolicy::Parallel;
    const RegionMesh b = mesh_region(source, box, p);
    EXPECT_EQ(a.mesh.points_world, b.mesh.points_world);
    EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
    EXPECT_EQ(a.vertex_key, b.vertex_key);
}

// Regions of different grids or params: a key with two positions is an
// error, never a silently wrong mesh, in both overloads.
TEST(MeshRegion, StitchRejectsAKeyWithTwoPositions) {
    const GeneratedVolume g = generate_volume("gen:sphere:12");
    const VolumeSource source(g.volume.view());
    const DualContourParams p{.isovalue = g.default_isovalue};
    const CellBox grid = cell_grid(g.volume.geometry(), false);
    const CellBox lower{grid.lo, {grid.hi.x(), grid.hi.y(), 6}};
    const CellBox upper{{grid.lo.x(), grid.lo.y(), 6}, grid.hi};
    std::vector<RegionMesh> parts{mesh_region(source, lower, p), mesh_region(source, upper, p)};
    ASSERT_NO_THROW(stitch_regions(std::span<const RegionMesh>(parts)));
    // Move one shared vertex of the upper region by one ulp.
    const std::vector<std::uint64_t>& a = parts[0].vertex_key;
    auto& b = parts[1];
    std::size_t shared = b.vertex_key.size();
    for (std::size_t v = 0; v < b.vertex_key.size() && shared == b.vertex_key.size(); ++v)
        if (std::find(a.begin(), a.end(), b.vertex_key[v]) != a.end()) shared = v;
    ASSERT_LT(shared, b.vertex_key.size());
    b.mesh.points_world[shared].x() = std::nextafter(b.mesh.points_world[shared].x(), 1e9);
    EXPECT_THROW(stitch_regions(std::span<const RegionMesh>(parts)), std::logic_error);
    EXPECT_THROW(stitch_regions(std::move(parts)), std::logic_error);
}

TEST(MeshRegion, BadInputIsRejected) {
    const GeneratedVolume g = generate_volume("gen:sphere:16");
    const VolumeSource source(g.volume.view());
    const DualContourParams open{.isovalue = g.default_isovalue};
    // Cells run over [0, 15) open, [−1, 16) closed.
    EXPECT_THROW(mesh_region(source, {{0, 0, 0}, {16, 4, 4}}, open), InvalidInput);
    EXPECT_THROW(mesh_region(source, {{-1, 0, 0}, {4, 4, 4}}, open), InvalidInput);
    DualContourParams closed = open;
    closed.close_boundary = true;
    EXPECT_NO_THROW(mesh_region(source, {{-1, 0, 0}, {16, 4, 4}}, closed));
    EXPECT_THROW(mesh_region(source, {{-2, 0, 0}, {4, 4, 4}}, closed), InvalidInput);
    DualContourParams nan = open;
    nan.isovalue = std::nan("");
    EXPECT_THROW(mesh_region(source, {{0, 0, 0}, {4, 4, 4}}, nan), InvalidInput);
    VolumeGeometry geo;
    geo.dims = {4, 4, 4};
    EXPECT_THROW(FieldSource(geo, nullptr), InvalidInput);
    const FieldSource nan_field(geo, [](const Eigen::Vector3d&) { return std::nan(""); });
    EXPECT_THROW(mesh_region(nan_field, {{0, 0, 0}, {3, 3, 3}}, open), InvalidInput);
}

}  // namespace
}  // namespace isoray
