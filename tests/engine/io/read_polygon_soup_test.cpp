#include "engine/io/read_polygon_soup.h"

#include <sys/stat.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <string>
#include <string_view>
#include <utility>

#include "engine/exceptions.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;

class ReadPolygonSoup : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info =
            ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = fs::temp_directory_path() /
               ("isoray_soup_" + std::to_string(::getpid()) + "_" +
                info->name());
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    fs::path write(std::string_view name, std::string_view bytes) const {
        const fs::path p = dir_ / name;
        std::ofstream out(p, std::ios::binary);
        out.write(bytes.data(), std::streamsize(bytes.size()));
        return p;
    }
    fs::path dir_;
};

//! Expects `read_polygon_soup(p)` to throw `E` with every one of `parts` in
//! its message.
template <class E>
void expect_error(const fs::path& p,
                  std::initializer_list<std::string_view> parts) {
    try {
        read_polygon_soup(p);
        ADD_FAILURE() << p << " was accepted";
    } catch (const E& e) {
        const std::string what = e.what();
        for (std::string_view part : parts)
            EXPECT_NE(what.find(part), std::string::npos)
                << "message \"" << what << "\" lacks \"" << part << "\"";
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type, message: " << e.what();
    }
}

template <class T>
void put(std::string& s, T v) {
    char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    s.append(b, sizeof(T));  // little endian host: the test runs on x86-64
}

const std::string kTetPoints = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";

std::string ascii_ply(std::string_view faces_decl, std::string_view faces) {
    return "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
           "property float y\nproperty float z\n" +
           std::string(faces_decl) + "end_header\n" + kTetPoints +
           std::string(faces);
}

const std::string kFaceDecl =
    "element face 4\nproperty list uchar int vertex_indices\n";
const std::string kTetFaces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

//! A binary little-endian PLY of the tetrahedron; `count` replaces the
//! length of the first face's index list.
std::string binary_ply(std::uint32_t first_count = 3) {
    std::string s =
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\n"
        "property float x\nproperty float y\nproperty float z\n"
        "element face 4\nproperty list uint int vertex_indices\nend_header\n";
    const float pts[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (const auto& p : pts)
        for (float c : p) put(s, c);
    const int faces[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int f = 0; f < 4; ++f) {
        put(s, f == 0 ? first_count : std::uint32_t{3});
        for (int v : faces[f]) put(s, std::int32_t(v));
    }
    return s;
}

//! A binary STL of `n` triangles whose header claims `claimed`.
std::string binary_stl(std::uint32_t claimed, int n) {
    std::string s(80, ' ');
    put(s, claimed);
    for (int t = 0; t < n; ++t) {
        for (int k = 0; k < 12; ++k) put(s, float(k % 3 == t % 3));
        s.append(2, '\0');
    }
    return s;
}

TEST_F(ReadPolygonSoup, ValidTetrahedronReadsInEveryFormat) {
    const std::string obj = "v " + std::string("0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n") +
                            "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    const std::string off = "OFF\n4 4 6\n" + kTetPoints + kTetFaces;
    for (const fs::path& p :
         {write("a.ply", ascii_ply(kFaceDecl, kTetFaces)),
          write("b.ply", binary_ply()), write("t.obj", obj),
          write("t.off", off)}) {
        SCOPED_TRACE(p.filename().string());
        const PolygonSoupResult r = read_polygon_soup(p);
        EXPECT_EQ(r.mesh.points_world.size(), 4u);
        EXPECT_EQ(r.mesh.triangles.size(), 4u);
    }
    const PolygonSoupResult stl =
        read_polygon_soup(write("t.stl", binary_stl(2, 2)));
    EXPECT_EQ(stl.mesh.triangles.size(), 2u);
}

// Each count below would make CGAL's readers allocate (or loop over) far
// more than the file could hold; the reader must refuse it at once.
TEST_F(ReadPolygonSoup, CountsFarBeyondTheFileSizeFailFast) {
    const auto start = std::chrono::steady_clock::now();
    expect_error<IoError>(
        write("huge.ply",
              ascii_ply("element face 1000000000000\n"
                        "property list uchar int vertex_indices\n",
                        kTetFaces)),
        {"huge.ply", "1000000000000", "face"});
    expect_error<IoError>(
        write("noprops.ply",
              "ply\nformat binary_little_endian 1.0\nelement junk 100000000000\n"
              "end_header\n"),
        {"junk"});
    expect_error<IoError>(write("bigface.ply", binary_ply(0xFFFFFFFFu)),
                          {"bigface.ply", "face", "truncated"});
    expect_error<IoError>(
        write("bigface_ascii.ply",
              ascii_ply(kFaceDecl, "3000000000 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")),
        {"face", "truncated"});
    expect_error<IoError>(
        write("huge.off", "OFF\n1000000000 1000000000 0\n" + kTetPoints),
        {"huge.off", "1000000000 vertices"});
    expect_error<IoError>(
        write("bigface.off", "OFF\n4 1 0\n" + kTetPoints + "1000000000 0 1 2\n"),
        {"bigface.off", "corner count"});
    expect_error<IoError>(write("huge.stl", binary_stl(0xFFFFFFFFu, 1)),
                          {"huge.stl"});
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5));
}

TEST_F(ReadPolygonSoup, TruncatedBodiesAreIoErrors) {
    const std::string ply = binary_ply();
    expect_error<IoError>(write("cut.ply", ply.substr(0, ply.size() - 7)),
                          {"cut.ply", "truncated"});
    const std::string stl = binary_stl(3, 3);
    expect_error<IoError>(write("cut.stl", stl.substr(0, stl.size() - 30)),
                          {"cut.stl"});
    expect_error<IoError>(
        write("cut.off", "OFF\n4 4 6\n" + kTetPoints + "3 0 2 1\n"),
        {"cut.off"});
    expect_error<IoError>(
        write("cut_ascii.ply", ascii_ply(kFaceDecl, "3 0 2 1\n3 0 1")),
        {"cut_ascii.ply", "truncated"});
}

TEST_F(ReadPolygonSoup, IndicesOutOfRangeOrNegativeAreInvalidInput) {
    struct Case {
        std::string name;
        std::string bytes;
    };
    for (const Case& c : {
             Case{"high.ply", ascii_ply(kFaceDecl, "3 0 2 9\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")},
             Case{"negative.ply", ascii_ply(kFaceDecl, "3 0 -1 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")},
             // OBJ indices start at 1; CGAL reads 0 as "relative 0", one
             // past the last vertex.
             Case{"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n"},
             Case{"high.off", "OFF\n4 1 0\n" + kTetPoints + "3 0 1 4\n"},
             Case{"negative.off", "OFF\n4 1 0\n" + kTetPoints + "3 0 -1 2\n"},
             Case{"fraction.off", "OFF\n4 1 0\n" + kTetPoints + "3 0 1.5 2\n"},
         }) {
        SCOPED_TRACE(c.name);
        expect_error<InvalidInput>(write(c.name, c.bytes),
                                   {c.name, "out of range"});
    }
}

// CGAL's OBJ reader itself refuses indices past the end of the vertex list
// and relative ones reaching before the first vertex; the message
// says that this is one of the possible causes.
TEST_F(ReadPolygonSoup, ObjIndicesOutOfRangeAreIoErrorsSayingSo) {
    for (const auto& [name, bytes] :
         {std::pair<std::string, std::string>{"high.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n"},
          {"negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -9\n"}}) {
        SCOPED_TRACE(name);
        expect_error<IoError>(write(name, bytes), {name, "out of range"});
    }
}

// Found by fuzz_read_polygon_soup: a COFF vertex line with fewer numbers
// than a position made CGAL's scan_color read past them (heap overflow
// under ASan). Such a line is now an error, and colours are never read.
TEST_F(ReadPolygonSoup, ColouredOffVertexLineWithoutAPositionIsIoError) {
    expect_error<IoError>(
        write("short.off", "COFF\n4 2 0\n0 05\n1 0 0 255 0 0 255\n"
                           "0 1 0 9 9 9 255\n0 0 1 9 9 9 255\n"
                           "3 0 2 1\n3 0 1 3\n"),
        {"short.off", "off"});
    const PolygonSoupResult r = read_polygon_soup(
        write("ok.off", "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                        "0 1 0 0 0 255 255\n3 0 1 2 9 9 9\n"));
    EXPECT_EQ(r.mesh.points_world.size(), 3u);
    EXPECT_EQ(r.mesh.triangles.size(), 1u);
}

//! A big-endian int32, as binary OFF stores its integers.
void put_be(std::string& s, std::uint32_t v) {
    for (int shift = 24; shift >= 0; shift -= 8) s += char((v >> shift) & 0xffu);
}

//! "OFF BINARY" with the given counts, then `body`.
std::string binary_off(std::int32_t nv, std::int32_t nf, std::int32_t ne,
                       std::string_view body = {}) {
    std::string s = "OFF BINARY\n";
    for (std::int32_t n : {nv, nf, ne}) put_be(s, std::uint32_t(n));
    return s + std::string(body);
}

//! The binary OFF body of the tetrahedron's points and its first `faces`
//! faces, each followed by a colour count of 0.
std::string binary_tet_body(int faces) {
    std::string s;
    const float pts[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    for (const auto& p : pts)
        for (float c : p) {
            std::uint32_t u = 0;
            std::memcpy(&u, &c, sizeof u);
            put_be(s, u);
        }
    const int tris[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    for (int f = 0; f < faces; ++f) {
        put_be(s, 3);
        for (int v : tris[f]) put_be(s, std::uint32_t(v));
        put_be(s, 0);  // colour components
    }
    return s;
}

// Every binary face ends with its colour count; a reader that does not
// skip it takes the count for the next face's corner count.
TEST_F(ReadPolygonSoup, BinaryOffReadsEveryFacePastItsColourCount) {
    const PolygonSoupResult r = read_polygon_soup(
        write("tet.off", binary_off(4, 4, 6, binary_tet_body(4))));
    ASSERT_EQ(r.mesh.points_world.size(), 4u);
    ASSERT_EQ(r.mesh.triangles.size(), 4u);
    EXPECT_EQ(r.mesh.triangles[1], (std::array<std::uint32_t, 3>{0, 1, 3}));
    EXPECT_EQ(r.mesh.triangles[3], (std::array<std::uint32_t, 3>{1, 2, 3}));
}

// Found by fuzz_read_polygon_soup: CGAL's OFF header scanner doubles the
// edge count in an int and converts 2.1 · (vertices + faces + 10) to int,
// undefined behaviour (UBSan: signed overflow) for large or negative counts.
// Such headers are refused before CGAL scans them, with a message naming
// the count.
TEST_F(ReadPolygonSoup, OffCountsBeyondIntArithmeticOrTheFileAreIoErrors) {
    struct Case {
        std::string name;
        std::string bytes;
        std::string says;
    };
    const std::string tet = binary_tet_body(1);
    for (const Case& c : {
             // The finding: every count 0x72727272 ("rrrr").
             Case{"finding.off", binary_off(0x72727272, 0x72727272, 0x72727272),
                  "beyond what the reader supports"},
             Case{"edges.off", binary_off(4, 1, (1 << 30) + 1, tet),
                  "1073741825 edges, beyond what the reader supports"},
             Case{"negative_vertices.off", binary_off(-1, 1, 0, tet),
                  "negative vertex count (-1)"},
             Case{"negative_faces.off", binary_off(4, -3, 0, tet),
                  "negative face count (-3)"},
             Case{"negative_edges.off", binary_off(4, 1, -2000000000, tet),
                  "negative edge count"},
             Case{"beyond_file.off", binary_off(1000, 1, 0, tet),
                  "bytes after it can hold"},
             Case{"text_edges.off", "OFF\n4 1 2000000000\n" + kTetPoints + "3 0 1 2\n",
                  "2000000000 edges"},
             Case{"text_vertices.off", "OFF\n3000000000 1 0\n" + kTetPoints,
                  "vertex count 3000000000 is beyond int range"},
             Case{"text_sum.off", "OFF\n600000000 600000000 0\n" + kTetPoints,
                  "beyond what the reader supports"},
             Case{"ndim_negative.off", "nOFF\n3\n-5 1 0\n" + kTetPoints,
                  "negative vertex count (-5)"},
             Case{"cut_counts.off", "OFF BINARY\n\0\0\0\4\0\0"s,
                  "binary counts cut short"},
         }) {
        SCOPED_TRACE(c.name);
        expect_error<IoError>(write(c.name, c.bytes), {c.name, c.says});
    }
}

// Found by fuzz_read_polygon_soup: CGAL reads a vertex's x, y and z as
// float or double and a halfedge's source and target as uint through an
// unchecked dynamic_cast, so "property int32 y" dereferenced a null pointer
// (UBSan: member call on null pointer).
TEST_F(ReadPolygonSoup, PlyCoordinateOrHalfedgeIndexOfAnotherTypeIsIoError) {
    const std::string faces = kFaceDecl + "end_header\n" + kTetPoints + kTetFaces;
    const std::string head = "ply\nformat ascii 1.0\nelement vertex 4\n";
    struct Case {
        std::string name;
        std::string bytes;
        std::string says;
    };
    for (const Case& c : {
             Case{"int_y.ply",
                  head + "property float x\nproperty int32 y\nproperty float z\n" + faces,
                  "vertex property 'y' is of type int32, need float or double"},
             Case{"list_x.ply",
                  head + "property list uchar float x\nproperty float y\n"
                         "property float z\n" + faces,
                  "vertex property 'x' is a list"},
             Case{"float_source.ply",
                  head + "property float x\nproperty float y\nproperty float z\n" +
                      kFaceDecl + "element halfedge 1\nproperty float source\n"
                      "property uint target\nend_header\n" + kTetPoints + kTetFaces +
                      "0 1\n",
                  "halfedge property 'source' is of type float, need uint"},
         }) {
        SCOPED_TRACE(c.name);
        expect_error<IoError>(write(c.name, c.bytes), {c.name, c.says});
    }
    // Double coordinates are read like float ones.
    const PolygonSoupResult r = read_polygon_soup(write(
        "double.ply", head + "property double x\nproperty double y\n"
                             "property float64 z\n" + faces));
    EXPECT_EQ(r.mesh.points_world.size(), 4u);
    EXPECT_EQ(r.mesh.triangles.size(), 4u);
}

TEST_F(ReadPolygonSoup, DirectoryFifoAndMissingFileAreIoErrors) {
    fs::create_directory(dir_ / "d.ply");
    expect_error<IoError>(dir_ / "d.ply", {"d.ply", "not a regular file"});
    ASSERT_EQ(::mkfifo((dir_ / "f.off").c_str(), 0600), 0);
    expect_error<IoError>(dir_ / "f.off", {"f.off", "not a regular file"});
    expect_error<IoError>(dir_ / "none.stl", {"none.stl", "no such file"});
}

}  // namespace
}  // namespace isoray
