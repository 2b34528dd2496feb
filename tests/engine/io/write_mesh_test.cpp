#include "engine/io/write_mesh.h"

#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/io/atomic_file.h"
#include "engine/uniform/dual_contour.h"
#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "engine/io/read_polygon_soup.h"
#include "engine/io/to_openmesh.h"
#include "tests/support/written_mesh_checks.h"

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

// Cube with two faces as triangle pairs and four quads, at coordinates that
// need all printed digits: both face kinds in one file.
IndexedMesh mixed_mesh() {
    IndexedMesh m = cube_mesh();
    for (auto& p : m.points_world)
        p = p * 0.7310585786300049 + Eigen::Vector3d(-0.1, 1.0 / 3, 2e-3);
    for (int i = 0; i < 2; ++i) {
        const auto q = m.quads[std::size_t(i)];
        m.triangles.push_back({q[0], q[1], q[2]});
        m.triangles.push_back({q[0], q[2], q[3]});
    }
    m.quads.erase(m.quads.begin(), m.quads.begin() + 2);
    return m;
}

// Octahedron: triangles only.
IndexedMesh triangle_mesh() {
    IndexedMesh m;
    m.points_world = {{0.5, 0, 0},
                      {-0.5, 0, 0},
                      {0, std::sqrt(2.0), 0},
                      {0, -std::sqrt(2.0), 0},
                      {0, 0, 1e-7},
                      {0, 0, -12345.678}};
    m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                   {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    return m;
}

IndexedMesh torus_mesh() {
    const GeneratedVolume g = generate_volume("gen:torus:24");
    return dual_contour(g.volume.view(), {.isovalue = g.default_isovalue,
                                          .faces = FaceKind::Quads})
        .mesh;
}

struct NamedMesh {
    const char* name;
    IndexedMesh mesh;
};

std::vector<NamedMesh> test_meshes() {
    return {{"mixed", mixed_mesh()},
            {"triangles", triangle_mesh()},
            {"torus", torus_mesh()}};
}

struct FileCase {
    const char* ext;
    bool binary;
};
// Every format × encoding write_mesh offers (OBJ is text only).
constexpr FileCase kFileCases[] = {
    {".ply", true},  {".ply", false}, {".obj", false}, {".off", true},
    {".off", false}, {".stl", true},  {".stl", false}};

// The former write_mesh, kept as the oracle: a half-edge copy written by
// OpenMesh's own exporter.
void write_through_halfedge_copy(const IndexedMesh& mesh, const fs::path& p,
                                 bool binary) {
    const MeshFormat format = mesh_format_for(p);
    IndexedMesh split;
    const IndexedMesh* source = &mesh;
    if (format == MeshFormat::Stl) {
        split.points_world = mesh.points_world;
        split.triangles = mesh.triangles;
        for (const auto& q : mesh.quads) {
            split.triangles.push_back({q[0], q[1], q[2]});
            split.triangles.push_back({q[0], q[2], q[3]});
        }
        source = &split;
    }
    const IsoMesh om = to_openmesh(*source).mesh;
    OpenMesh::IO::Options options;
    if (binary && format != MeshFormat::Obj)
        options += OpenMesh::IO::Options::Binary;
    ASSERT_TRUE(OpenMesh::IO::write_mesh(om, p.string(), options));
}

std::string file_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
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

// The format OpenMesh writes as its own half-edge export does: binary STL
// (PLY goes through CGAL, text has more digits, OFF is text).
TEST_F(WriteMesh, BinaryStlBytesEqualTheHalfedgeCopyExport) {
    for (const NamedMesh& m : test_meshes()) {
        // Byte identity holds where to_openmesh copies faces as they are.
        ASSERT_EQ(to_openmesh(m.mesh).stats.faces_split_off, 0u) << m.name;
        ASSERT_FALSE(m.mesh.triangles.empty() && m.mesh.quads.empty());
        for (const FileCase c : {FileCase{".stl", true}}) {
            const std::string stem =
                std::string(m.name) + (c.binary ? "_bin" : "_txt") + c.ext;
            SCOPED_TRACE(stem);
            const fs::path now = dir_ / ("new_" + stem);
            const fs::path before = dir_ / ("old_" + stem);
            write_mesh(m.mesh, now,
                       {.binary = c.binary, .precision = CoordinatePrecision::Float});
            write_through_halfedge_copy(m.mesh, before, c.binary);
            const std::string a = file_bytes(now), b = file_bytes(before);
            EXPECT_GT(a.size(), 0u);
            EXPECT_TRUE(a == b) << a.size() << " vs " << b.size() << " bytes";
        }
    }
}

TEST_F(WriteMesh, FloatFilesReadBackWithCountsPositionsAndFaces) {
    for (const NamedMesh& m : test_meshes()) {
        const IndexedMesh& in = m.mesh;
        for (const FileCase c : kFileCases) {
            const fs::path p = dir_ / (std::string(m.name) +
                                       (c.binary ? "_bin" : "_txt") + c.ext);
            SCOPED_TRACE(p.filename().string());
            write_mesh(in, p,
                       {.binary = c.binary, .precision = CoordinatePrecision::Float});
            EXPECT_EQ(test::degenerate_faces_as_read(p), 0u);
            const IsoMesh back = read_mesh(p);
            const IndexedMesh out = from_openmesh(back);
            const bool stl = std::string(c.ext) == ".stl";
            // Float files hold float32, text ones with 9 significant digits
            // (max_digits10): both read back as the float32 rounding.
            auto expect_near = [&](const Eigen::Vector3d& got,
                                   const Eigen::Vector3d& want) {
                for (int a = 0; a < 3; ++a)
                    EXPECT_EQ(float(got[a]), float(want[a]));
            };
            EXPECT_EQ(back.n_vertices(), in.points_world.size());
            if (stl) {
                // STL stores a triangle soup: check each triangle's corners.
                ASSERT_EQ(out.quads.size(), 0u);
                ASSERT_EQ(out.triangles.size(),
                          in.triangles.size() + 2 * in.quads.size());
                std::vector<std::array<std::uint32_t, 3>> want = in.triangles;
                for (const auto& q : in.quads) {
                    want.push_back({q[0], q[1], q[2]});
                    want.push_back({q[0], q[2], q[3]});
                }
                for (std::size_t f = 0; f < want.size(); ++f)
                    for (int k = 0; k < 3; ++k)
                        expect_near(out.points_world[out.triangles[f][k]],
                                    in.points_world[want[f][k]]);
            } else {
                ASSERT_EQ(out.points_world.size(), in.points_world.size());
                for (std::size_t v = 0; v < in.points_world.size(); ++v)
                    expect_near(out.points_world[v], in.points_world[v]);
                EXPECT_EQ(out.triangles, in.triangles);
                EXPECT_EQ(out.quads, in.quads);
            }
            if (HasFailure()) return;
        }
    }
}

// Default precision: every coordinate is read back as the double written,
// by a reader that shares no code with the writer (CGAL's soup readers).
TEST_F(WriteMesh, DefaultFilesReadBackBitForBitInDouble) {
    for (const NamedMesh& m : test_meshes()) {
        for (const FileCase c : kFileCases) {
            if (std::string(c.ext) == ".stl") continue;  // float32 by format
            const fs::path p = dir_ / (std::string(m.name) +
                                       (c.binary ? "_bin" : "_txt") + c.ext);
            SCOPED_TRACE(p.filename().string());
            write_mesh(m.mesh, p, {.binary = c.binary});
            EXPECT_EQ(test::degenerate_faces_as_read(p), 0u);
            const IndexedMesh back = read_polygon_soup(p).mesh;
            EXPECT_EQ(back.points_world, m.mesh.points_world);
            EXPECT_EQ(back.triangles, m.mesh.triangles);
            EXPECT_EQ(back.quads, m.mesh.quads);
            if (HasFailure()) return;
        }
    }
}

TEST_F(WriteMesh, NonManifoldFacesKeepTheirVertexIndices) {
    // Three triangles on edge (0,1): a half-edge copy would add the third on
    // three new vertices; the file keeps the mesh as indexed.
    IndexedMesh fin;
    fin.points_world = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}};
    fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
    ASSERT_EQ(to_openmesh(fin).stats.faces_split_off, 1u);
    for (const char* name : {"fin.off", "fin.ply", "fin.obj"})
        for (CoordinatePrecision precision :
             {CoordinatePrecision::Double, CoordinatePrecision::Float}) {
            SCOPED_TRACE(name);
            write_mesh(fin, dir_ / name, {.precision = precision});
            const IndexedMesh back = read_polygon_soup(dir_ / name).mesh;
            EXPECT_EQ(back.points_world, fin.points_world);
            EXPECT_EQ(back.triangles, fin.triangles);
        }
}

TEST_F(WriteMesh, OffIsTextInBothPrecisions) {
    for (CoordinatePrecision precision :
         {CoordinatePrecision::Double, CoordinatePrecision::Float}) {
        write_mesh(cube_mesh(), dir_ / "c.off", {.binary = true, .precision = precision});
        EXPECT_EQ(file_bytes(dir_ / "c.off").substr(0, 4), "OFF\n");
    }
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
