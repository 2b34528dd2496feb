// Step 4 of dual_contour.h: the box (boundary) vertices, then each cell's face counts and their
// prefix sums: where every cell writes.

#include "engine/uniform/detail/mesher.h"

namespace isoray::detail {

void Mesher::collect_boundary_vertices() {
    boundary_keys_.clear();
    if (params_.close_boundary) return;
    const long n[3] = {sampler_.nx, sampler_.ny, sampler_.nz};
    for (long k = 0; k < n[2]; ++k)
        for (long j = 0; j < n[1]; ++j) {
            const bool jk_boundary =
                j == 0 || k == 0 || j == n[1] - 1 || k == n[2] - 1;
            for (long i = 0; i < n[0];
                 i = (jk_boundary || i == n[0] - 1) ? i + 1 : n[0] - 1) {
                const long p[3] = {i, j, k};
                for (int a = 0; a < 3; ++a) {
                    if (p[a] + 1 >= n[a]) continue;
                    bool on_box = false;
                    for (int d = 0; d < 3; ++d)
                        if (d != a && (p[d] == 0 || p[d] == n[d] - 1))
                            on_box = true;
                    if (!on_box) continue;
                    if (sign_at(i, j, k) !=
                        sign_at(i + (a == 0), j + (a == 1), k + (a == 2)))
                        boundary_keys_.push_back(edge_key(i, j, k, a));
                }
            }
        }
}

// Embedded meshes: c's cut edges at its V0 corner that lie off the box
// (their four ring cells are in the grid). c owns their crossings,
// numbered after its plan's vertices in edge order.
std::uint16_t Mesher::owned_edge_points(const ActiveCell& c) const {
    if (!params_.embedded) return 0;
    std::uint16_t m = std::uint16_t(kCutEdges[c.sign_case] & kOwnedEdges);
    if (is_interior(c)) return m;
    for (unsigned left = m; left != 0; left &= left - 1) {
        const int e = std::countr_zero(left);
        for (const auto& o : kEdgeRings[std::size_t(e)].offset)
            if (!grid_.contains(c.i + o[0], c.j + o[1], c.k + o[2])) {
                m &= std::uint16_t(~(1u << e));
                break;
            }
    }
    return m;
}

int Mesher::owned_edge_point_count(const ActiveCell& c) const {
    if (!params_.embedded) return 0;
    if (is_interior(c)) return kOwnedCutEdgeCount[c.sign_case];
    return std::popcount(unsigned(owned_edge_points(c)));
}

// Embedded meshes: the vertex at the crossing of c's cut edge e: a box
// crossing, or the one its owner (the cell at the edge's low end) has.
std::uint32_t Mesher::edge_point_id(const ActiveCell& c, int e,
                                    Neighbours& near) const {
    const auto& lo = cube::kCornerOffset[std::size_t(
        cube::kEdgeCorners[std::size_t(e)][0])];
    const int axis = cube::kEdgeAxis[std::size_t(e)];
    const long i = c.i + lo[0], j = c.j + lo[1], k = c.k + lo[2];
    if (!params_.close_boundary) {
        const long p[3] = {i, j, k};
        const long n[3] = {sampler_.nx, sampler_.ny, sampler_.nz};
        for (int d = 0; d < 3; ++d)
            if (d != axis && (p[d] == 0 || p[d] == n[d] - 1))
                return boundary_vertex(i, j, k, axis);
    }
    const ActiveCell& o =
        (i == c.i && j == c.j && k == c.k) ? c : near.at(c, i, j, k);
    const int v0_edge = axis == 0 ? 0 : axis == 1 ? 3 : 8;
    const unsigned below = unsigned(owned_edge_points(o)) &
                           ((1u << v0_edge) - 1u);
    return o.first_vertex + std::uint32_t(o.vertex_count) +
           std::uint32_t(std::popcount(below));
}

// 4. Face counts → scan.
// Faces are built as triangles and quads; Triangles mode splits the
// quads at the very end (split_quads), once every vertex is final.
void Mesher::count_faces() {
    for_each_chunk([&](ChunkOffsets& chunk, std::size_t c0, std::size_t c1) {
        Neighbours near(*this);
        std::uint32_t nt = 0, nq = 0;
        for (std::size_t q = c0; q < c1; ++q) {
            ActiveCell& cell = cells_[q];
            cell.first_triangle = std::uint16_t(nt);
            cell.first_quad = std::uint16_t(nq);
            if (params_.embedded) {
                for_each_embedded_face<false>(
                    cell, nullptr, near,
                    [&](const std::uint32_t*, int n, const Diamond*) {
                        if (n == 4) ++nq;
                        else ++nt;
                    });
                continue;
            }
            if (emits_only_owned_quads(cell, is_interior(cell))) {
                nt += cell.inner_count;
                nq += kOwnedCutEdgeCount[cell.sign_case];
                continue;
            }
            for_each_face<false>(cell, nullptr, near,
                                 [&](const std::uint32_t*, int n, bool) {
                                     if (n == 4) ++nq;
                                     else ++nt;
                                 });
        }
        if (nt > std::numeric_limits<std::uint16_t>::max() ||
            nq > std::numeric_limits<std::uint16_t>::max())
            throw std::logic_error(
                "dual_contour: a chunk owns more than 2^16 faces");
        chunk.triangles = nt;
        chunk.quads = nq;
    });
    std::size_t t = 0, u = 0;
    for (ChunkOffsets& chunk : chunks_) {
        chunk.first_triangle = t;
        chunk.first_quad = u;
        t += chunk.triangles;
        u += chunk.quads;
    }
    if (t > std::numeric_limits<std::uint32_t>::max() ||
        u > std::numeric_limits<std::uint32_t>::max())
        throw InvalidInput("dual_contour: more than 2^32 faces");
    triangle_total_ = t;
    quad_total_ = u;
}

}  // namespace isoray::detail
