#pragma once
// Degeneracy of a mesh file as written: read back by CGAL's readers (not
// the writer), in the coordinates the file holds.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <gtest/gtest.h>

#include <cstddef>
#include <filesystem>
#include <utility>

#include "engine/io/read_polygon_soup.h"
#include "engine/io/write_mesh.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/temp_dir.h"

namespace isoray::test {

//! Faces with a repeated position within one face, or with three
//! consecutive corners collinear by an exact orientation predicate (a quad
//! counts if either triangle of a split would be flat).
inline std::size_t degenerate_faces_as_read(const std::filesystem::path& file) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    const IndexedMesh m = read_polygon_soup(file).mesh;
    std::size_t bad = 0;
    const auto point = [&](std::uint32_t v) {
        const Eigen::Vector3d& p = m.points_world[v];
        return K::Point_3(p.x(), p.y(), p.z());
    };
    for (const auto& f : faces_of(m)) {
        bool degenerate = false;
        for (std::size_t a = 0; a < f.size(); ++a)
            for (std::size_t b = a + 1; b < f.size(); ++b)
                degenerate |= m.points_world[f[a]] == m.points_world[f[b]];
        for (std::size_t a = 0; a < f.size() && !degenerate; ++a)
            degenerate |= CGAL::collinear(point(f[a]), point(f[(a + 1) % f.size()]),
                                          point(f[(a + 2) % f.size()]));
        bad += degenerate;
    }
    return bad;
}

//! `m` as a float32 binary PLY at `file` holds it, read back, with the
//! file's degenerate faces (degenerate_faces_as_read).
struct AsWritten {
    IndexedMesh mesh;
    std::size_t degenerate_faces = 0;
};
inline AsWritten as_written_float32(const IndexedMesh& m,
                                    const std::filesystem::path& file) {
    write_mesh(m, file, {.precision = CoordinatePrecision::Float});
    return {read_polygon_soup(file).mesh, degenerate_faces_as_read(file)};
}

//! The same in a test: `m` as written to `dir`, read back, expecting no
//! degenerate face in the file.
inline IndexedMesh as_written(const IndexedMesh& m, const TempDir& dir) {
    AsWritten w = as_written_float32(m, dir.path() / "mesh.ply");
    EXPECT_EQ(w.degenerate_faces, 0u);
    return std::move(w.mesh);
}

}  // namespace isoray::test
