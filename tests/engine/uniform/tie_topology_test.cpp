//! Ties: volumes whose samples equal the isovalue. The tie convention is
//! "a sample equal to iso is positive", i.e. the surface of the perturbed
//! field f − (iso − δ) for δ → 0⁺ (symbolic perturbation iso − 0⁺). On data
//! quantised to multiples of q, no critical value lies in [iso − δ, iso) for
//! δ well below q, so the mesh at iso must have exactly the topology of the
//! tie-free field at iso − δ: the reference here classifies every cell at
//! iso − δ, where no sample and no saddle equals the isovalue, so none of
//! the tie paths of the classifier or the meshers runs (the generic
//! classifier is checked against a lattice oracle in its own suite). A
//! lattice oracle cannot judge the ties themselves: under iso − 0⁺ two
//! positive regions meeting at a face saddle equal to iso are joined by a
//! neck of zero width, which no finite sampling resolves.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <algorithm>
#include <iterator>
#include <filesystem>
#include <string>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/baselines/marching_cubes.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_polygon_soup.h"
#include "engine/io/write_mesh.h"
#include "tests/support/cell_graph_topology.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/tie_checks.h"
#include "tests/support/written_mesh_checks.h"

namespace isoray {
namespace {

using test::integer_field;
using test::TieField;

// A smooth field (two blobs and a ripple) rounded to integers, as a CT
// stored in uint8: ties where the rounded field equals the isovalue.
TieField rounded_smooth_field(int n, int iso) {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(n, n, n);
    TieField f{"rounded smooth n=" + std::to_string(n) + " iso=" +
                   std::to_string(iso),
               Volume(g, DType::UInt8), double(iso), 1.0};
    auto s = f.volume.samples<std::uint8_t>();
    const double c = 0.5 * (n - 1);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double x = (i - c) / c, y = (j - c) / c, z = (k - c) / c;
                const double r2 = x * x + y * y + z * z;
                double v = 12 * std::exp(-4 * r2) +
                           3 * std::sin(5 * x) * std::cos(4 * y) * std::sin(3 * z);
                const bool border = i == 0 || j == 0 || k == 0 || i + 1 == n ||
                                    j + 1 == n || k + 1 == n;
                v = border ? 0 : std::clamp(std::round(v + 3), 0.0, 255.0);
                s[std::size_t((k * n + j) * n + i)] = std::uint8_t(v);
            }
    return f;
}

TieField generated(const std::string& spec, double iso, double quantum) {
    return {spec, generate_volume(spec).volume, iso, quantum};
}

// The perturbed reference: every cell classified at iso − δ, δ = q/1024
// (nothing is removed: a sample at iso among lower ones is, under iso − 0⁺,
// a small closed surface around it).
test::CellGraphTopology perturbed_reference(const TieField& f) {
    return test::cell_graph_topology(f.volume.view(), f.iso - f.quantum / 1024);
}

std::vector<TieField> quantised_suite() {
    std::vector<TieField> out;
    for (int seed = 1; seed <= 60; ++seed) {
        const int n = 5 + seed % 10;
        const int levels = seed % 2 ? 4 : 8;
        out.push_back(generated("gen:random:" + std::to_string(n) + ":seed=" +
                                    std::to_string(seed) +
                                    ":border=1:levels=" + std::to_string(levels),
                                0.5, 1.0 / levels));
    }
    for (std::uint32_t seed = 1; seed <= 24; ++seed)
        out.push_back(integer_field(6 + int(seed % 7), 2 + int(seed % 3),
                                    1 + int(seed % 2), seed));
    for (int iso : {2, 4, 7, 10}) out.push_back(rounded_smooth_field(20, iso));
    return out;
}

void expect_perturbed_topology(const TieField& f, const IndexedMesh& m) {
    const test::CellGraphTopology ref = perturbed_reference(f);
    EXPECT_TRUE(test::is_closed(m)) << test::describe(m);
    EXPECT_TRUE(test::is_two_manifold(m)) << test::describe(m);
    EXPECT_EQ(test::degenerate_face_count(m), 0u);
    EXPECT_EQ(test::euler_characteristic(m), ref.euler);
    EXPECT_EQ(long(test::connected_components(m)), ref.components);
}

TEST(Ties, DualMeshHasThePerturbedFieldsTopology) {
    for (const TieField& f : quantised_suite()) {
        SCOPED_TRACE(f.name);
        for (PlacementMode mode :
             {PlacementMode::Projected, PlacementMode::Diagonal}) {
            const DualContourResult r = dual_contour(
                f.volume.view(), {.isovalue = f.iso, .placement = mode});
            expect_perturbed_topology(f, r.mesh);
            EXPECT_EQ(r.stats.shallow_tie_vertices, 0u);
            EXPECT_EQ(r.stats.attachment_fallbacks, 0u);
        }
        if (HasFailure()) return;
    }
}

TEST(Ties, AdaptiveMeshHasThePerturbedFieldsTopology) {
    for (const TieField& f : quantised_suite()) {
        SCOPED_TRACE(f.name);
        const AdaptiveContourResult r =
            adaptive_contour(f.volume.view(), {.isovalue = f.iso, .tolerance = 1});
        expect_perturbed_topology(f, r.mesh);
        if (HasFailure()) return;
    }
}

// The saddle of (xy + yz + zx)/4 sits exactly on a sample equal to iso = 0:
// under iso − 0⁺ the two cones of {f ≥ 0} meet there through a neck.
TEST(Ties, SaddleAtASampleEqualToIsoFollowsThePerturbation) {
    for (int n : {7, 9, 11}) {
        SCOPED_TRACE(n);
        VolumeGeometry g;
        g.dims = Eigen::Vector3i(n, n, n);
        TieField f{"saddle", Volume(g, DType::Float32), 0.0, 0.25};
        auto s = f.volume.samples<float>();
        const int c = n / 2;
        for (int k = 0; k < n; ++k)
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const int x = i - c, y = j - c, z = k - c;
                    const bool border = i == 0 || j == 0 || k == 0 ||
                                        i + 1 == n || j + 1 == n || k + 1 == n;
                    s[std::size_t((k * n + j) * n + i)] =
                        border ? -1.0f : float(x * y + y * z + z * x) / 4;
                }
        const DualContourResult r = dual_contour(f.volume.view(), {.isovalue = 0});
        expect_perturbed_topology(f, r.mesh);
        EXPECT_GT(r.stats.tie_vertices, 0u);
    }
}

// Open surfaces end on the box; where a box sample equals iso, the
// crossings on the box edges around it must stay apart (a fuzzer found them
// welded into one vertex, making two edges non-manifold, on the 5³ field
// of values 0..3 below at iso 3).
TEST(Ties, OpenSurfacesThroughTieSamplesOnTheBoxStayManifold) {
    std::vector<TieField> fields;
    {
        VolumeGeometry g;
        g.dims = Eigen::Vector3i(5, 5, 5);
        TieField f{"fuzzer finding", Volume(g, DType::Float32), 3.0, 1.0};
        const float values[] = {
            1, 0, 1, 2, 2, 0, 1, 1, 1, 2, 3, 2, 1, 0, 3, 3, 2, 3, 2, 2, 3, 2, 2, 3, 1,
            1, 0, 1, 1, 3, 1, 3, 3, 3, 3, 3, 2, 1, 0, 1, 2, 2, 3, 3, 0, 1, 3, 3, 1, 0,
            0, 1, 0, 3, 1, 1, 1, 2, 3, 1, 1, 3, 3, 1, 2, 1, 2, 3, 0, 1, 2, 3, 0, 3, 3,
            1, 3, 3, 1, 3, 3, 1, 2, 3, 0, 2, 2, 3, 0, 1, 2, 3, 2, 0, 2, 1, 2, 2, 0, 2,
            3, 3, 2, 0, 0, 2, 3, 2, 1, 2, 3, 3, 2, 2, 0, 2, 0, 3, 3, 1, 2, 2, 2, 0, 1};
        std::copy(std::begin(values), std::end(values), f.volume.samples<float>().begin());
        fields.push_back(std::move(f));
    }
    for (int seed = 1; seed <= 40; ++seed) {
        const int levels = seed % 2 ? 4 : 8;
        fields.push_back(generated("gen:random:" + std::to_string(4 + seed % 8) +
                                       ":seed=" + std::to_string(seed) +
                                       ":levels=" + std::to_string(levels),
                                   0.5, 1.0 / levels));
    }
    for (const TieField& f : fields) {
        SCOPED_TRACE(f.name);
        for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads}) {
            const DualContourResult r =
                dual_contour(f.volume.view(), {.isovalue = f.iso, .faces = faces});
            EXPECT_TRUE(test::is_two_manifold(r.mesh)) << test::describe(r.mesh);
            EXPECT_EQ(test::degenerate_face_count(r.mesh), 0u);
            EXPECT_EQ(test::coincident_vertex_count(r.mesh), 0u);
            const AdaptiveContourResult a = adaptive_contour(
                f.volume.view(), {.isovalue = f.iso, .tolerance = 1, .faces = faces});
            EXPECT_TRUE(test::is_two_manifold(a.mesh)) << test::describe(a.mesh);
            EXPECT_EQ(test::degenerate_face_count(a.mesh), 0u);
        }
        if (HasFailure()) return;
    }
}

// Found by the mesh fuzzer: on this 7×4×6 field at iso 7, samples at iso
// on a cell edge make the perturbed piece a sliver along that edge, whose
// point at the largest ε was still closer to the cell's face than float32
// resolves (a shallow tie vertex); the sliver's own shrunk edges hold
// deeper points.
TEST(Ties, SliverPiecesAlongATieEdgeGetDeepVertices) {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(7, 4, 6);
    TieField f{"fuzzer finding", Volume(g, DType::Float32), 7.0, 1.0};
    const float values[] = {
        1, 7, 7, 8, 6, 0, 0, 5, 2, 0, 3, 1, 5, 5, 3, 2, 3, 1, 0, 0, 0, 0, 0, 2, 7, 0, 0, 6,
        6, 0, 7, 3, 1, 2, 1, 0, 0, 0, 0, 1, 3, 2, 0, 2, 2, 7, 7, 1, 4, 1, 4, 1, 2, 4, 3, 8,
        8, 0, 7, 6, 3, 5, 4, 8, 3, 6, 7, 0, 8, 7, 0, 1, 8, 8, 2, 6, 8, 0, 0, 0, 6, 3, 2, 0,
        3, 6, 1, 1, 8, 8, 0, 7, 6, 3, 5, 4, 8, 3, 6, 7, 0, 8, 7, 0, 1, 8, 8, 2, 6, 8, 3, 2,
        0, 3, 0, 3, 4, 1, 6, 3, 6, 5, 7, 8, 8, 4, 0, 3, 5, 2, 0, 8, 7, 7, 5, 7, 0, 8, 7, 5,
        2, 6, 2, 8, 2, 1, 0, 3, 4, 8, 4, 4, 8, 3, 0, 0, 0, 0, 0, 6, 5, 4, 1, 8, 7, 1, 4, 2};
    std::copy(std::begin(values), std::end(values), f.volume.samples<float>().begin());
    for (PlacementMode mode : {PlacementMode::Projected, PlacementMode::Diagonal}) {
        const DualContourResult r = dual_contour(
            f.volume.view(), {.isovalue = f.iso, .placement = mode, .close_boundary = true});
        EXPECT_EQ(r.stats.shallow_tie_vertices, 0u);
        EXPECT_TRUE(test::is_closed(r.mesh));
        EXPECT_TRUE(test::is_two_manifold(r.mesh));
    }
}

// Found by the mesh fuzzer: int16 samples at iso 0 beside samples of −1
// and of ±10⁴ in one cell. Shifting the whole cell by ε (up to 1e-3 of
// max|T|, ~20) turns the −1 samples positive long before the tie vertices
// are float32-deep; moving only the corners nearer iso than ε out to ±ε,
// each keeping its sign, reaches the depth.
TEST(Ties, TiesBesideSamplesOneQuantumAwayGetDeepVertices) {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(4, 4, 4);
    TieField f{"fuzzer finding", Volume(g, DType::Int16), 0.0, 1.0};
    std::vector<std::int16_t> values = {-8433, -20174, 6384, 11886, 147, 0, 0, 0, 0, 0, 0,
                                        0, 0, 0, 0, 0, 0, 0, -256, -1, -1, -1, -1, -1,
                                        -1, -1, -1, -1, -1, -1, 255};
    values.resize(64, 0);
    std::copy(values.begin(), values.end(), f.volume.samples<std::int16_t>().begin());
    for (PlacementMode mode : {PlacementMode::Projected, PlacementMode::Diagonal}) {
        const DualContourResult r = dual_contour(
            f.volume.view(), {.isovalue = f.iso, .placement = mode, .close_boundary = true});
        EXPECT_GT(r.stats.tie_vertices, 0u);
        EXPECT_EQ(r.stats.shallow_tie_vertices, 0u);
        test::expect_clean_closed(r.mesh);
        const Volume padded = test::padded(f.volume.view(), value_range(f.volume.view()).min);
        test::expect_exact_or_tie_perturbed(padded.view(), f.iso, r);
    }
}

// Seeds 1 to 3 (tie_topology_slow_test.cpp: 1 to 8).
TEST(Ties, NearCriticalIsovaluesGiveCleanClosedManifoldsWithTheirTopology) {
    test::expect_near_critical_isovalues_clean_with_their_topology(1, 3);
}

// Every format, binary and text, double (default) and float precision: no
// face of a tie mesh collapses in the file as written.
TEST(Ties, WrittenMeshesHoldNoDegenerateFace) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("isoray_ties_" + std::to_string(::testing::UnitTest::
                                                          GetInstance()->random_seed()));
    std::filesystem::create_directories(dir);
    std::vector<TieField> fields;
    std::vector<TieField> suite = quantised_suite();
    for (std::size_t i = 0; i < suite.size(); i += 7) fields.push_back(std::move(suite[i]));
    for (const TieField& f : fields) {
        SCOPED_TRACE(f.name);
        for (FaceKind faces : {FaceKind::Triangles, FaceKind::Quads}) {
            const DualContourResult r =
                dual_contour(f.volume.view(), {.isovalue = f.iso, .faces = faces});
            ASSERT_GT(r.stats.tie_vertices, 0u);
            for (const char* ext : {".ply", ".obj", ".off", ".stl"})
                for (bool binary : {true, false})
                    for (CoordinatePrecision precision :
                         {CoordinatePrecision::Double, CoordinatePrecision::Float}) {
                        const auto file = dir / (std::string("m") + ext);
                        SCOPED_TRACE(std::string(ext) + (binary ? " binary" : " text") +
                                     (precision == CoordinatePrecision::Float ? " float"
                                                                              : " double"));
                        write_mesh(r.mesh, file, {.binary = binary, .precision = precision});
                        EXPECT_EQ(test::degenerate_faces_as_read(file), 0u);
                    }
        }
        // Marching Cubes and the adaptive mesher, written in float32.
        const std::vector<std::pair<const char*, IndexedMesh>> others = {
            {"marching cubes", marching_cubes(f.volume.view(), {.isovalue = f.iso}).mesh},
            {"adaptive", adaptive_contour(f.volume.view(), {.isovalue = f.iso, .tolerance = 1}).mesh}};
        for (const auto& [name, mesh] : others)
            for (const char* ext : {".ply", ".stl"}) {
                SCOPED_TRACE(std::string(name) + ext);
                const auto file = dir / (std::string("o") + ext);
                write_mesh(mesh, file, {.precision = CoordinatePrecision::Float});
                EXPECT_EQ(test::degenerate_faces_as_read(file), 0u);
            }
        if (HasFailure()) break;
    }
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace isoray
