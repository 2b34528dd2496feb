#include "engine/write_mesh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/atomic_file.h"
#include "engine/exceptions.h"
#include "engine/to_openmesh.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;

// A unit cube surface as 6 outward quads over 8 corners: V = 8, F = 6,
// E = 12, χ = 2.
IndexedMesh cube_mesh() {
    IndexedMesh m;
    for (int c = 0; c < 8; ++c)
        m.points_world.emplace_back(c & 1, (c >> 1) & 1, (c >> 2) & 1);
    m.quads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
               {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    return m;
}

class TempDir : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("isoray_write_mesh_" + std::to_string(::testing::UnitTest::
                    GetInstance()->random_seed()) + "_" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override { fs::remove_all(dir_); }
    std::size_t files_in_dir() const {
        return std::size_t(std::distance(fs::directory_iterator(dir_),
                                         fs::directory_iterator()));
    }
    fs::path dir_;
};

using WriteMesh = TempDir;

TEST_F(WriteMesh, EveryFormatRoundTripsThroughOpenMesh) {
    const IndexedMesh cube = cube_mesh();
    struct Case {
        const char* name;
        bool binary;
        std::size_t faces;  // STL holds triangles: 6 quads → 12 triangles
    };
    for (const Case c : {Case{"a.ply", true, 6}, Case{"b.ply", false, 6},
                         Case{"c.obj", false, 6}, Case{"d.off", true, 6},
                         Case{"e.off", false, 6}, Case{"f.stl", true, 12},
                         Case{"g.stl", false, 12}}) {
        SCOPED_TRACE(c.name);
        const fs::path p = dir_ / c.name;
        write_mesh(cube, p, {.binary = c.binary});
        ASSERT_TRUE(fs::exists(p));
        const IsoMesh back = read_mesh(p);
        EXPECT_EQ(back.n_faces(), c.faces);
        // STL has no shared vertices in the file; OpenMesh's reader merges
        // coincident ones back, so every format gives V = 8, χ = 2.
        EXPECT_EQ(back.n_vertices(), 8u);
        EXPECT_EQ(int(back.n_vertices()) - int(back.n_edges()) +
                      int(back.n_faces()),
                  2);
        for (const auto v : back.vertices()) {
            const auto& q = back.point(v);
            for (int a = 0; a < 3; ++a)
                EXPECT_TRUE(q[a] == 0.0 || q[a] == 1.0) << q[a];
        }
    }
    EXPECT_EQ(files_in_dir(), 7u);  // no temporary files left behind
}

TEST_F(WriteMesh, BinaryAndAsciiPlyDiffer) {
    write_mesh(cube_mesh(), dir_ / "bin.ply", {.binary = true});
    write_mesh(cube_mesh(), dir_ / "txt.ply", {.binary = false});
    std::ifstream b(dir_ / "bin.ply"), t(dir_ / "txt.ply");
    std::string hb((std::istreambuf_iterator<char>(b)), {}),
        ht((std::istreambuf_iterator<char>(t)), {});
    EXPECT_NE(hb.find("format binary_little_endian"), std::string::npos);
    EXPECT_NE(ht.find("format ascii"), std::string::npos);
}

TEST_F(WriteMesh, UnknownExtensionIsUsageErrorAndWritesNothing) {
    EXPECT_THROW(write_mesh(cube_mesh(), dir_ / "out.xyz"), UsageError);
    EXPECT_THROW(write_mesh(cube_mesh(), dir_ / "noext"), UsageError);
    EXPECT_EQ(files_in_dir(), 0u);
    EXPECT_EQ(mesh_format_for("A.PLY"), MeshFormat::Ply);
}

TEST_F(WriteMesh, UnwritablePathIsIoErrorAndLeavesNoFile) {
    EXPECT_THROW(write_mesh(cube_mesh(), dir_ / "missing" / "out.ply"),
                 IoError);
    // A regular file where a folder is expected.
    std::ofstream(dir_ / "file") << "x";
    EXPECT_THROW(write_mesh(cube_mesh(), dir_ / "file" / "out.ply"), IoError);
    fs::create_directory(dir_ / "sub.ply");
    EXPECT_THROW(write_mesh(cube_mesh(), dir_ / "sub.ply"), IoError);
    EXPECT_EQ(files_in_dir(), 2u);  // "file" and "sub.ply" only
}

TEST_F(WriteMesh, FailedWriteKeepsThePreviousFileIntact) {
    const fs::path p = dir_ / "keep.ply";
    std::ofstream(p) << "previous";
    EXPECT_THROW(write_file_atomically(p,
                                       [](const fs::path& tmp) {
                                           std::ofstream(tmp) << "partial";
                                           return false;
                                       }),
                 IoError);
    EXPECT_THROW(write_file_atomically(p,
                                       [](const fs::path& tmp) -> bool {
                                           std::ofstream(tmp) << "partial";
                                           throw std::runtime_error("boom");
                                       }),
                 std::runtime_error);
    std::ifstream in(p);
    std::string s;
    in >> s;
    EXPECT_EQ(s, "previous");
    EXPECT_EQ(files_in_dir(), 1u);
}

TEST(ToOpenMesh, KeepsOrderAndSplitsOffNonManifoldFaces) {
    const IndexedMesh cube = cube_mesh();
    const ToOpenMeshResult r = to_openmesh(cube);
    EXPECT_EQ(r.stats.faces_split_off, 0u);
    EXPECT_EQ(from_openmesh(r.mesh), cube);

    // Three triangles on one edge (0,1): the third cannot be represented.
    IndexedMesh fin;
    fin.points_world = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    const ToOpenMeshResult f = to_openmesh(fin);
    EXPECT_EQ(f.stats.faces_split_off, 1u);
    EXPECT_EQ(f.mesh.n_faces(), 3u);
    EXPECT_EQ(f.mesh.n_vertices(), 8u);
}

TEST(ReadMesh, MissingFileIsIoError) {
    EXPECT_THROW(read_mesh("/nonexistent/isoray.ply"), IoError);
}

}  // namespace
}  // namespace isoray
