// Streamed meshing (engine/region/stream_mesh.h): brick by brick with a
// vertex front, the mesh is the whole grid's region mesh (uniform and
// adaptive; random, tie, analytic and real fields; open and closed;
// triangles and quads), the same bits for any memory limit and thread
// count, closed 2-manifold where the field is closed; empty grids give
// empty meshes; bad parameters are clear errors.

#include "engine/region/stream_mesh.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <unordered_map>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/io/read_volume.h"
#include "engine/region/mesh_adaptive_region.h"
#include "engine/volume/generate_volume.h"
#include "octree/parallel.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/region_checks.h"

namespace isoray {
namespace {

struct Field {
    std::string name;
    Volume volume;
    double iso;
};

std::vector<Field> fields() {
    std::vector<Field> out;
    for (const char* spec : {"gen:sphere:21", "gen:random:13:seed=4",
                             "gen:random:14:seed=7:levels=4:border=1", "gen:torus:18"}) {
        GeneratedVolume g = generate_volume(spec);
        out.push_back({spec, std::move(g.volume), g.default_isovalue});
    }
    return out;
}

IndexedMesh streamed(const SampleSource& s, const StreamMeshParams& p,
                     StreamMeshStats* stats = nullptr) {
    MeshCollector sink;
    const StreamMeshStats st = stream_mesh(s, p, sink);
    EXPECT_EQ(st.vertices, sink.mesh.points_world.size());
    EXPECT_EQ(st.triangles, sink.mesh.triangles.size());
    EXPECT_EQ(st.quads, sink.mesh.quads.size());
    if (stats) *stats = st;
    return std::move(sink.mesh);
}

void expect_closed_clean(const IndexedMesh& m) {
    EXPECT_TRUE(test::is_closed(m)) << test::describe(m);
    EXPECT_TRUE(test::is_two_manifold(m)) << test::describe(m);
    EXPECT_EQ(test::referenced_vertex_count(m), m.points_world.size());
    EXPECT_EQ(test::coincident_vertex_count(m), 0u);
}

// Closed meshes at iso 0.5: adaptive (tolerance 1, bricks of 8) or uniform
// (bricks of `uniform_brick`).
StreamMeshParams closed_at_half(bool adaptive, int uniform_brick) {
    StreamMeshParams p;
    if (adaptive) {
        AdaptiveRegionParams ap;
        ap.adaptive = {.isovalue = 0.5, .tolerance = 1.0, .close_boundary = true};
        ap.brick = 8;
        p.mesh = ap;
    } else {
        p.mesh = DualContourParams{.isovalue = 0.5, .close_boundary = true};
        p.brick = uniform_brick;
    }
    return p;
}

TEST(StreamMesh, UniformIsTheWholeRegionMeshForEveryBrickSizeAndOption) {
    for (const Field& f : fields()) {
        SCOPED_TRACE(f.name);
        const VolumeSource source(f.volume.view());
        for (bool close : {false, true})
            for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads})
                for (bool embedded : {true, false}) {
                    if (faces == FaceKind::Quads && embedded) continue;
                    const DualContourParams dp{.isovalue = f.iso, .faces = faces,
                                               .close_boundary = close, .embedded = embedded};
                    const RegionMesh whole =
                        mesh_region(source, cell_grid(f.volume.view().geometry, close), dp);
                    const auto want = test::canonical_by_position(whole.mesh);
                    for (int brick : {4, 7, 64}) {
                        SCOPED_TRACE("close " + std::to_string(close) + " brick " +
                                     std::to_string(brick) + " embedded " +
                                     std::to_string(embedded));
                        const IndexedMesh got = streamed(source, {.mesh = dp, .brick = brick});
                        EXPECT_EQ(got.points_world.size(), whole.mesh.points_world.size());
                        EXPECT_TRUE(test::canonical_by_position(got) == want);
                        if (close) expect_closed_clean(got);
                        if (HasFailure()) return;
                    }
                }
    }
}

TEST(StreamMesh, AdaptiveIsTheWholeRegionMeshOfTheSameBricks) {
    for (const Field& f : fields()) {
        SCOPED_TRACE(f.name);
        const VolumeSource source(f.volume.view());
        // Open plain and closed embedded: each option both ways.
        for (bool close : {false, true})
            for (bool embedded : {close}) {
                AdaptiveRegionParams ap;
                ap.adaptive = {.isovalue = f.iso, .tolerance = 1.0, .close_boundary = close,
                               .embedded = embedded};
                ap.brick = 8;
                const RegionMesh whole =
                    mesh_region(source, cell_grid(f.volume.view().geometry, close), ap);
                StreamMeshStats st;
                const IndexedMesh got = streamed(source, {.mesh = ap}, &st);
                EXPECT_EQ(got.points_world.size(), whole.mesh.points_world.size());
                EXPECT_TRUE(test::canonical_by_position(got) ==
                            test::canonical_by_position(whole.mesh));
                if (close) expect_closed_clean(got);
                EXPECT_GT(st.bricks, 1u);
                if (HasFailure()) return;
            }
    }
}

// Two tolerances by brick (a level-of-detail field) stream as they mesh.
TEST(StreamMesh, AdaptiveWithBrickTolerancesIsTheWholeRegionMesh) {
    const GeneratedVolume g = generate_volume("gen:sphere:30");
    const VolumeSource source(g.volume.view());
    AdaptiveRegionParams ap;
    ap.adaptive = {.isovalue = g.default_isovalue, .tolerance = 1.0, .close_boundary = true};
    ap.brick = 8;
    ap.brick_tolerance = [](const CellBox& b) { return b.lo.x() < 12 ? 0.0 : 2.0; };
    const RegionMesh whole = mesh_region(source, cell_grid(g.volume.view().geometry, true), ap);
    const IndexedMesh got = streamed(source, {.mesh = ap});
    EXPECT_TRUE(test::canonical_by_position(got) == test::canonical_by_position(whole.mesh));
    expect_closed_clean(got);
    EXPECT_EQ(test::euler_characteristic(got), 2);
}

TEST(StreamMesh, SameBitsForAnyMemoryLimitAndThreadCount) {
    const GeneratedVolume g = generate_volume("gen:random:12:seed=9:levels=4:border=1");
    const VolumeSource source(g.volume.view());
    for (bool adaptive : {false, true}) {
        SCOPED_TRACE(adaptive);
        StreamMeshParams p = closed_at_half(adaptive, 5);
        const IndexedMesh first = streamed(source, p);
        const std::size_t one = stream_mesh_brick_bytes(adaptive ? 8 : 5, DType::Float64, adaptive);
        for (std::size_t bricks : {1, 3}) {
            p.max_bytes = bricks * one;
            StreamMeshStats st;
            EXPECT_EQ(streamed(source, p, &st), first) << bricks;
            EXPECT_LE(st.bricks_in_flight, bricks);
        }
        p.max_bytes = 0;
        for (int threads : {1, 3}) {
            const IndexedMesh m = with_threads(threads, [&] { return streamed(source, p); });
            EXPECT_EQ(m, first) << threads << " threads";
        }
        if (auto* u = std::get_if<DualContourParams>(&p.mesh))
            u->policy = ExecutionPolicy::Sequential;
        else
            std::get<AdaptiveRegionParams>(p.mesh).adaptive.policy = ExecutionPolicy::Sequential;
        EXPECT_EQ(streamed(source, p), first);
    }
}

// The front forgets what no brick to come can use: on a sphere it holds far
// fewer vertices than the mesh has.
TEST(StreamMesh, TheFrontHoldsAFractionOfTheVertices) {
    const GeneratedVolume g = generate_volume("gen:sphere:48");
    const VolumeSource source(g.volume.view());
    StreamMeshStats st;
    const IndexedMesh m =
        streamed(source, {.mesh = DualContourParams{.isovalue = g.default_isovalue}, .brick = 8},
                 &st);
    EXPECT_GT(st.vertices, 0u);
    EXPECT_LT(st.peak_front_vertices * 4, st.vertices);
    EXPECT_EQ(st.bricks, 6u * 6u * 6u);
    EXPECT_GT(st.surface_bricks, 0u);
    EXPECT_LT(st.surface_bricks, st.bricks);
    expect_closed_clean(m);
}

TEST(StreamMesh, RealVolumesAreTheirWholeRegionMesh) {
    for (const char* name : {"nut.nhdr", "heart.nhdr"}) {
        SCOPED_TRACE(name);
        const LoadedVolume v = read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/" + name);
        const double iso = v.suggested_isovalue.value_or(0.5);
        const VolumeSource source(v.volume.view());
        const DualContourParams dp{.isovalue = iso, .close_boundary = true};
        const RegionMesh whole = mesh_region(source, cell_grid(v.volume.view().geometry, true), dp);
        const IndexedMesh got = streamed(source, {.mesh = dp, .brick = 16});
        EXPECT_TRUE(test::canonical_by_position(got) == test::canonical_by_position(whole.mesh));
        expect_closed_clean(got);
    }
}

// Ranges of bricks meshed apart, concatenated with each vertex numbered by
// the first range that has it (as the MPI mesher's ranks do), are the whole
// grid's stream bit for bit, in its order.
TEST(StreamMesh, BrickRangesConcatenateIntoTheWholeStream) {
    const GeneratedVolume g = generate_volume("gen:random:12:seed=3:levels=4:border=1");
    const VolumeSource source(g.volume.view());
    for (bool adaptive : {false, true}) {
        SCOPED_TRACE(adaptive);
        StreamMeshParams p = closed_at_half(adaptive, 4);
        MeshCollector whole;
        const StreamMeshStats all = stream_mesh(source, p, whole);
        std::mt19937 rng(11);
        for (int trial = 0; trial < 2; ++trial) {
            std::vector<std::size_t> cuts = {0, all.bricks};
            for (int c = 0; c < 3; ++c)
                cuts.push_back(std::uniform_int_distribution<std::size_t>(0, all.bricks)(rng));
            std::sort(cuts.begin(), cuts.end());
            IndexedMesh joined;
            std::unordered_map<std::uint64_t, std::uint32_t> number;
            for (std::size_t r = 0; r + 1 < cuts.size(); ++r) {
                p.first_brick = cuts[r];
                p.end_brick = cuts[r + 1];
                MeshCollector part;
                stream_mesh(source, p, part);
                std::vector<std::uint32_t> global(part.vertex_key.size());
                for (std::size_t v = 0; v < global.size(); ++v) {
                    const auto [it, fresh] = number.emplace(
                        part.vertex_key[v], std::uint32_t(joined.points_world.size()));
                    if (fresh) joined.points_world.push_back(part.mesh.points_world[v]);
                    global[v] = it->second;
                }
                for (auto t : part.mesh.triangles) {
                    for (auto& i : t) i = global[i];
                    joined.triangles.push_back(t);
                }
                for (auto q : part.mesh.quads) {
                    for (auto& i : q) i = global[i];
                    joined.quads.push_back(q);
                }
            }
            EXPECT_EQ(joined, whole.mesh) << "cuts " << cuts[1] << " " << cuts[2] << " "
                                          << cuts[3];
        }
        p.first_brick = all.bricks;
        p.end_brick = all.bricks + 5;
        MeshCollector none;
        EXPECT_EQ(stream_mesh(source, p, none).bricks, 0u);
        EXPECT_TRUE(none.mesh.points_world.empty());
    }
}

TEST(StreamMesh, KeysNameTheCellOrEdgeTheirVertexLiesOn) {
    const GeneratedVolume g = generate_volume("gen:random:9:seed=2");
    const VolumeSource source(g.volume.view());
    for (bool close : {false, true}) {
        const CellBox grid = cell_grid(g.volume.view().geometry, close);
        const RegionMesh m = mesh_region(
            source, grid, DualContourParams{.isovalue = 0.5, .close_boundary = close});
        ASSERT_GT(m.vertex_key.size(), 0u);
        for (std::size_t v = 0; v < m.vertex_key.size(); ++v) {
            const Eigen::Vector3i at = key_position(m.vertex_key[v], grid);
            const VolumeGeometry& geo = g.volume.view().geometry;
            const Eigen::Vector3d p =
                ((m.mesh.points_world[v] - geo.origin_world).array() / geo.spacing_world.array())
                    .matrix();  // in samples
            // A cell's vertex lies in its cell; an edge's crossing on its
            // edge, from the first sample at most one spacing along.
            EXPECT_TRUE(((p - at.cast<double>()).array() >= -1e-6).all() &&
                        ((p - at.cast<double>()).array() <= 1 + 1e-6).all())
                << "key " << m.vertex_key[v] << " at " << at.transpose() << " point "
                << p.transpose();
        }
    }
}

TEST(StreamMesh, AGridTheSurfaceMissesGivesAnEmptyMesh) {
    const GeneratedVolume g = generate_volume("gen:sphere:20");
    const VolumeSource source(g.volume.view());
    StreamMeshStats st;
    const IndexedMesh m =
        streamed(source, {.mesh = DualContourParams{.isovalue = 1e9, .close_boundary = true}}, &st);
    EXPECT_TRUE(m.points_world.empty());
    EXPECT_EQ(m.face_count(), 0u);
    EXPECT_EQ(st.surface_bricks, 0u);
}

TEST(StreamMesh, BadParametersAreClearErrors) {
    const GeneratedVolume g = generate_volume("gen:sphere:20");
    const VolumeSource source(g.volume.view());
    MeshCollector sink;
    const DualContourParams dp{.isovalue = g.default_isovalue};
    EXPECT_THROW(stream_mesh(source, {.mesh = dp, .brick = 3}, sink), InvalidInput);
    try {
        stream_mesh(source, {.mesh = dp, .brick = 64, .max_bytes = 1 << 20}, sink);
        ADD_FAILURE() << "a limit holding no brick was accepted";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("MiB"), std::string::npos) << e.what();
    }
    AdaptiveRegionParams ap;
    ap.adaptive.isovalue = g.default_isovalue;
    ap.brick = 12;
    EXPECT_THROW(stream_mesh(source, {.mesh = ap}, sink), InvalidInput);
    EXPECT_THROW(
        stream_mesh(source, {.mesh = DualContourParams{.isovalue = std::nan("")}}, sink),
        InvalidInput);
    EXPECT_TRUE(sink.mesh.points_world.empty());
}

}  // namespace
}  // namespace isoray
