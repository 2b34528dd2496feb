// The streamed PLY writer (engine/io/write_streamed_mesh.h): its file is
// byte for byte write_mesh's file of the same mesh (binary and text, both
// precisions; triangles, quads, both, none), whatever the pieces it came
// in; nothing is at the path before commit() and nothing is left behind
// when it is not called; bad paths are clear errors.

#include "engine/io/write_streamed_mesh.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "engine/exceptions.h"
#include "engine/region/stream_mesh.h"
#include "engine/uniform/dual_contour.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/temp_dir.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `m` handed over in random pieces: vertices first, each face after its
// vertices, as stream_mesh does.
void write_in_pieces(const IndexedMesh& m, StreamedMeshWriter& w, std::mt19937& rng) {
    const auto piece = [&](std::size_t left) {
        return std::min(left, std::uniform_int_distribution<std::size_t>(0, 50)(rng));
    };
    const std::span<const Eigen::Vector3d> v(m.points_world);
    for (std::size_t i = 0; i < v.size();) {
        const std::size_t n = piece(v.size() - i);
        w.add_vertices(v.subspan(i, n), {});
        i += n;
    }
    const std::span<const std::array<std::uint32_t, 3>> t(m.triangles);
    const std::span<const std::array<std::uint32_t, 4>> q(m.quads);
    std::size_t ti = 0, qi = 0;
    while (ti < t.size() || qi < q.size()) {
        const std::size_t nt = piece(t.size() - ti), nq = piece(q.size() - qi);
        w.add_faces(t.subspan(ti, nt), q.subspan(qi, nq));
        ti += nt;
        qi += nq;
    }
}

std::vector<IndexedMesh> meshes() {
    const GeneratedVolume g = generate_volume("gen:torus:16");
    std::vector<IndexedMesh> out;
    out.push_back(dual_contour(g.volume.view(), {.isovalue = g.default_isovalue}).mesh);
    out.push_back(dual_contour(g.volume.view(), {.isovalue = g.default_isovalue,
                                                 .faces = FaceKind::Quads,
                                                 .embedded = false})
                      .mesh);
    IndexedMesh mixed = out[1];
    for (std::size_t i = 0; i < mixed.quads.size(); i += 3) {
        const auto q = mixed.quads[i];
        mixed.triangles.push_back({q[0], q[1], q[2]});
    }
    out.push_back(mixed);
    out.push_back(IndexedMesh{});
    return out;
}

TEST(StreamedMeshWriter, FilesAreWriteMeshsBytesWhateverThePieces) {
    test::TempDir dir;
    std::mt19937 rng(5);
    int n = 0;
    for (const IndexedMesh& m : meshes())
        for (bool binary : {true, false})
            for (CoordinatePrecision precision :
                 {CoordinatePrecision::Double, CoordinatePrecision::Float}) {
                SCOPED_TRACE("mesh " + std::to_string(n) + " binary " + std::to_string(binary));
                const WriteMeshParams params{.binary = binary, .precision = precision};
                const fs::path want = dir.path() / ("want" + std::to_string(n) + ".ply");
                const fs::path got = dir.path() / ("got" + std::to_string(n) + ".ply");
                ++n;
                write_mesh(m, want, params);
                StreamedMeshWriter w(got, params);
                write_in_pieces(m, w, rng);
                EXPECT_FALSE(fs::exists(got));
                EXPECT_EQ(w.vertices(), m.points_world.size());
                EXPECT_EQ(w.triangles(), m.triangles.size());
                EXPECT_EQ(w.quads(), m.quads.size());
                w.commit();
                EXPECT_EQ(bytes_of(got), bytes_of(want));
            }
    // Only the outputs are left in the folder.
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(dir.path())) {
        EXPECT_EQ(e.path().filename().string()[0] != '.', true) << e.path();
        ++files;
    }
    EXPECT_EQ(files, std::size_t(2 * n));
}

TEST(StreamedMeshWriter, AStreamedMeshIsWrittenAsItsCollectedMesh) {
    test::TempDir dir;
    const GeneratedVolume g = generate_volume("gen:sphere:24");
    const VolumeSource source(g.volume.view());
    const StreamMeshParams p{.mesh = DualContourParams{.isovalue = g.default_isovalue,
                                                       .close_boundary = true},
                             .brick = 8};
    MeshCollector collected;
    stream_mesh(source, p, collected);
    StreamedMeshWriter w(dir.path() / "sphere.ply");
    stream_mesh(source, p, w);
    w.commit();
    write_mesh(collected.mesh, dir.path() / "collected.ply");
    EXPECT_EQ(bytes_of(dir.path() / "sphere.ply"), bytes_of(dir.path() / "collected.ply"));
    EXPECT_GT(collected.mesh.triangles.size(), 0u);
}

TEST(StreamedMeshWriter, NothingIsLeftWithoutCommitAndBadPathsAreErrors) {
    test::TempDir dir;
    {
        StreamedMeshWriter w(dir.path() / "never.ply");
        const std::vector<Eigen::Vector3d> v(10, Eigen::Vector3d::Ones());
        w.add_vertices(v, {});
    }
    EXPECT_TRUE(fs::is_empty(dir.path()));
    EXPECT_THROW(StreamedMeshWriter(dir.path() / "mesh.obj"), UsageError);
    EXPECT_THROW(StreamedMeshWriter(dir.path() / "missing" / "mesh.ply"), IoError);
    EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace isoray
