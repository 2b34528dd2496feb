// Uniform dual contouring against the independent lattice topology reference
// (tests/support/trilinear_topology.h): heavy, so labelled `slow` (run by the
// README test command, not repeated under the sanitizers).

#include "engine/uniform/dual_contour.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "engine/volume/generate_volume.h"
#include "engine/io/read_volume.h"
#include "octree/parallel.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/trilinear_topology.h"
#include "tests/support/volume_helpers.h"

namespace isoray {
namespace {

using std::numbers::pi;

using test::expect_clean;
using test::expect_clean_closed;
using test::expect_exact_or_tie_perturbed;
using test::expect_glued_as_classified;
using test::shared;
using test::worst_vertex_distance;

TEST(DualContour, AnalyticFieldsMatchIndependentLatticeTopology) {
    for (const char* spec : {"gen:gyroid:24", "gen:marschner-lobb:33",
                             "gen:tangle:28", "gen:spheres:32:gap=0.5",
                             "gen:torus:24"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        const double iso = g.default_isovalue;
        const DualContourResult r =
            dual_contour(v, {.isovalue = iso, .close_boundary = true});
        expect_clean_closed(r.mesh);
        const Volume p = test::padded(v, value_range(v).min);
        const auto ref = test::stable_trilinear_topology(p.view(), iso, 4);
        ASSERT_TRUE(ref) << "lattice reference unstable";
        EXPECT_EQ(test::euler_characteristic(r.mesh), ref->surface_euler());
        EXPECT_EQ(long(test::connected_components(r.mesh)),
                  ref->surface_components());
        // Vertices of the padding layer lie in the padded volume's cells;
        // gyroid samples within rounding of iso at the box corners make
        // near-ties there.
        expect_exact_or_tie_perturbed(p.view(), iso, r);
    }
}

// The independent reference on random fields: dense trilinear up-sampling
// with digital topology (tests/support/trilinear_topology.h).
TEST(DualContour, RandomBorderedFieldsMatchIndependentLatticeTopology) {
    int escalated = 0;
    for (int seed = 1; seed <= 60; ++seed) {
        const int n = 4 + seed % 3;  // 4³ … 6³: up to 64 per cell stays cheap
        const std::string spec = "gen:random:" + std::to_string(n) +
                                 ":seed=" + std::to_string(seed) + ":border=1";
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const DualContourResult r =
            dual_contour(g.volume.view(), {.isovalue = 0.5});
        const test::LatticeVerdict verdict = test::lattice_confirms(
            g.volume.view(), 0.5, long(test::connected_components(r.mesh)),
            test::euler_characteristic(r.mesh), 8, 64);
        EXPECT_TRUE(verdict.confirmed)
            << "lattice at s=" << verdict.resolution << ": "
            << verdict.topology.surface_components() << " components, chi "
            << verdict.topology.surface_euler() << "; mesh "
            << test::connected_components(r.mesh) << ", chi "
            << test::euler_characteristic(r.mesh);
        escalated += verdict.resolution > 16;
    }
    RecordProperty("escalated_beyond_16", escalated);
}

// Real volumes closed by padding, against the lattice reference.
TEST(DualContour, RealVolumesMatchIndependentLatticeTopology) {
    struct Case {
        const char* file;
        double iso;
    };
    for (const Case c : {Case{"nut.nhdr", 127.5}, Case{"heart.nhdr", 100.5},
                         Case{"water.nhdr", 0.05}, Case{"imide.nhdr", 0.25},
                         Case{"em_1c3w.nhdr", 0.09}}) {
        SCOPED_TRACE(c.file);
        if (!std::filesystem::exists(shared(c.file)))
            GTEST_SKIP() << "shared data not present";
        const LoadedVolume in = read_volume(shared(c.file).string());
        const VolumeView v = in.volume.view();
        const DualContourResult r =
            dual_contour(v, {.isovalue = c.iso, .close_boundary = true});
        const Volume p = test::padded(v, value_range(v).min);
        const test::LatticeVerdict verdict = test::lattice_confirms(
            p.view(), c.iso, long(test::connected_components(r.mesh)),
            test::euler_characteristic(r.mesh), 2, 8);
        EXPECT_TRUE(verdict.confirmed)
            << "lattice at s=" << verdict.resolution << ": "
            << verdict.topology.surface_components() << " components, chi "
            << verdict.topology.surface_euler() << "; mesh "
            << test::connected_components(r.mesh) << ", chi "
            << test::euler_characteristic(r.mesh);
    }
}

}  // namespace
}  // namespace isoray
