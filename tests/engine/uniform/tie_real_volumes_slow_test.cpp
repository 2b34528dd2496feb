//! Real volumes at integer isovalues, where samples equal the isovalue
//! (brainsmall at 30: 3,008 of them; heart at 100): every mesher's output,
//! written with default options and in float32, holds no degenerate face
//! as read back, and the dual mesh keeps the perturbed field's topology.

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/baselines/marching_cubes.h"
#include "engine/uniform/dual_contour.h"
#include "engine/io/read_volume.h"
#include "engine/io/write_mesh.h"
#include "tests/support/cell_graph_topology.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/volume_helpers.h"
#include "tests/support/written_mesh_checks.h"

namespace isoray {
namespace {

TEST(TiesOnRealVolumes, WrittenMeshesHoldNoDegenerateFaceAndKeepThePerturbedTopology) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("isoray_real_ties_" +
                      std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
    std::filesystem::create_directories(dir);
    struct Case {
        const char* file;
        double iso;
    };
    for (const Case c : {Case{"brainsmall.nhdr", 30}, Case{"heart.nhdr", 100}}) {
        SCOPED_TRACE(std::string(c.file) + " iso " + std::to_string(c.iso));
        const auto path = std::filesystem::path(ISORAY_SHARED_DATA_DIR) / c.file;
        if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data not present";
        const LoadedVolume in = read_volume(path.string());
        const VolumeView v = in.volume.view();
        const DualContourResult dual =
            dual_contour(v, {.isovalue = c.iso, .close_boundary = true});
        ASSERT_GT(dual.stats.tie_vertices, 0u);
        // Some tie vertices keep less than the full float32 margin here
        // (shallow_tie_vertices > 0); what matters is checked below: no
        // face collapses in the file.
        EXPECT_TRUE(test::is_closed(dual.mesh));
        EXPECT_TRUE(test::is_two_manifold(dual.mesh));
        // uint8 data: quantum 1, the perturbed field at iso − 1/1024.
        const Volume padded = test::padded(v, value_range(v).min);
        const test::CellGraphTopology ref =
            test::cell_graph_topology(padded.view(), c.iso - 1.0 / 1024);
        EXPECT_EQ(test::euler_characteristic(dual.mesh), ref.euler);
        EXPECT_EQ(long(test::connected_components(dual.mesh)), ref.components);
        const std::pair<const char*, IndexedMesh> meshes[] = {
            {"dual", dual.mesh},
            {"adaptive", adaptive_contour(v, {.isovalue = c.iso, .tolerance = 1}).mesh},
            {"marching cubes", marching_cubes(v, {.isovalue = c.iso}).mesh}};
        for (const auto& [name, mesh] : meshes)
            for (const char* ext : {".ply", ".stl"})
                for (CoordinatePrecision precision :
                     {CoordinatePrecision::Double, CoordinatePrecision::Float}) {
                    SCOPED_TRACE(std::string(name) + ext +
                                 (precision == CoordinatePrecision::Float ? " float" : ""));
                    const auto file = dir / (std::string("m") + ext);
                    write_mesh(mesh, file, {.precision = precision});
                    EXPECT_EQ(test::degenerate_faces_as_read(file), 0u);
                }
    }
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace isoray
