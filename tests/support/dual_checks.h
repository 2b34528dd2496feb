#pragma once
// Mesh expectations shared by the dual-contouring suites (gtest assertions
// on top of tests/support/mesh_checks.h).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/read_volume.h"
#include "engine/uniform/dual_contour.h"
#include "tests/support/cell_graph_topology.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/volume_helpers.h"

namespace isoray::test {

inline void expect_clean(const IndexedMesh& m) {
    EXPECT_TRUE(is_two_manifold(m)) << describe(m);
    EXPECT_EQ(degenerate_face_count(m), 0u);
    EXPECT_EQ(duplicate_face_count(m), 0u);
    EXPECT_EQ(coincident_vertex_count(m), 0u);
}

inline void expect_clean_closed(const IndexedMesh& m) {
    EXPECT_TRUE(is_closed(m)) << describe(m);
    expect_clean(m);
}

inline double worst_vertex_distance(const VolumeView& v, double iso,
                             const IndexedMesh& m) {
    double worst = 0;
    for (const Eigen::Vector3d& p : m.points_world)
        worst = std::max(worst, voxel_distance_to_surface(v, iso, p));
    return worst;
}

// Vertices are exact (1e-9 voxel) except those the mesher placed on the
// tie-perturbed surface f = iso ∓ ε (at most stats.tie_vertices of them),
// whose value residual is bounded by the largest ε tried, 1e-3·max|T| of
// their cell (max|T| ≤ the value range): ε grows from 1e-8·max|T| until the
// vertex is far enough inside its cell to survive float32 rounding. Edge
// crossings nearer a sample than 64 float32 steps are kept that far off it
// (and counted with them): their residual is that distance (cell units,
// below 1e-3 for grids under ~1000 samples a side) times the edge's |ΔT|.
inline void expect_exact_or_tie_perturbed(const VolumeView& v, double iso,
                                   const DualContourResult& r) {
    const ValueRange range = value_range(v);
    const double bound = (1e-3 + 1e-12) * (range.max - range.min);  // + rounding
    std::size_t inexact = 0;
    for (const Eigen::Vector3d& p : r.mesh.points_world) {
        // Residual |f − iso| from the same independent evaluation. Exact:
        // within 1e-9 voxel, or (near a saddle at iso, where the gradient
        // vanishes and the distance estimate with it) a residual at the
        // root solver's bound, 1e-12 of the value range.
        const double g = trilinear_value(v, p) - iso;
        if (voxel_distance_to_surface(v, iso, p) <= 1e-9 ||
            std::abs(g) <= 1e-12 * (range.max - range.min))
            continue;
        ++inexact;
        EXPECT_LE(std::abs(g), bound) << p.transpose();
    }
    EXPECT_LE(inexact, r.stats.tie_vertices);
}

inline void expect_glued_as_classified(const VolumeView& v, double iso,
                                const IndexedMesh& m) {
    const CellGraphTopology ref = cell_graph_topology(v, iso);
    EXPECT_EQ(euler_characteristic(m), ref.euler);
    EXPECT_EQ(long(connected_components(m)), ref.components);
}

inline std::filesystem::path shared(const std::string& name) {
    return std::filesystem::path(ISORAY_SHARED_DATA_DIR) / name;
}

struct RealVolumeCase {
    const char* file;  // in the shared data directory
    double iso;
};

// Each shared volume at its isovalue: the open mesh clean, without
// attachment fallbacks, every vertex exact or on the tie-perturbed surface;
// the closed mesh clean and closed, likewise against the padded field.
// Skips the test when the shared data is not present.
inline void expect_real_volumes_clean_and_exact(const std::vector<RealVolumeCase>& cases) {
    for (const RealVolumeCase& c : cases) {
        SCOPED_TRACE(std::string(c.file) + " iso " + std::to_string(c.iso));
        if (!std::filesystem::exists(shared(c.file)))
            GTEST_SKIP() << "shared data not present";
        const LoadedVolume in = read_volume(shared(c.file).string());
        const VolumeView v = in.volume.view();
        const DualContourResult open = dual_contour(v, {.isovalue = c.iso});
        expect_clean(open.mesh);
        EXPECT_EQ(open.stats.attachment_fallbacks, 0u);
        expect_exact_or_tie_perturbed(v, c.iso, open);
        const DualContourResult closed =
            dual_contour(v, {.isovalue = c.iso, .close_boundary = true});
        expect_clean_closed(closed.mesh);
        const Volume p = padded(v, value_range(v).min);
        expect_exact_or_tie_perturbed(p.view(), c.iso, closed);
        if (::testing::Test::HasFailure()) return;
    }
}

}  // namespace isoray::test
