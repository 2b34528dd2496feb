// Step 5 of dual_contour.h: every cell writes its vertices and faces at its offsets (count,
// prefix sum, fill: no locks).

#include "engine/uniform/detail/mesher.h"

namespace isoray::detail {

// Embedded meshes: the crossings of the cut edges c owns.
void Mesher::write_edge_points(const ActiveCell& c, const PlannedCell& w,
                               IndexedMesh& mesh, Stats& st) {
    std::size_t at = std::size_t(c.first_vertex) + c.vertex_count;
    for (unsigned left = owned_edge_points(c); left != 0; left &= left - 1) {
        const int e = std::countr_zero(left);
        bool clamped = false;
        mesh.points_world[at] = to_world(c, edge_crossing(w.values, e, clamped));
        st.tie_vertices += clamped;
        ++st.edge_points;
        suspect_[at] = 0;
        if (!vertex_edge_.empty()) {
            const auto& o = cube::kCornerOffset[std::size_t(
                cube::kEdgeCorners[std::size_t(e)][0])];
            vertex_edge_[at] = edge_id(c.i + o[0], c.j + o[1], c.k + o[2],
                                       cube::kEdgeAxis[std::size_t(e)]);
        }
        ++at;
    }
}

// 5. Write vertices and faces at their offsets.
Stats Mesher::fill(DualContourResult& out) {
    IndexedMesh& mesh = out.mesh;
    if (ws_) {
        move_emptied(mesh.points_world, ws_->points);
        move_emptied(mesh.triangles, ws_->triangles);
        move_emptied(mesh.quads, ws_->quads);
    }
    const std::size_t vertices = cell_vertices_ + boundary_keys_.size();
    detail::resize_on_huge_pages(mesh.points_world, vertices);
    // In triangle mode the quad split appends two per quad: room for
    // them now, so that it neither reallocates nor copies.
    detail::reserve_on_huge_pages(
        mesh.triangles, triangle_total_ + (params_.faces == FaceKind::Triangles
                                               ? 2 * quad_total_
                                               : 0));
    detail::resize_on_huge_pages(mesh.triangles, triangle_total_);
    detail::resize_on_huge_pages(mesh.quads, quad_total_);
    if (params_.embedded) detail::resize_on_huge_pages(diamonds_, quad_total_);
    detail::resize_on_huge_pages(suspect_, vertices);
    if (record_cells_) {
        detail::resize_on_huge_pages(vertex_cell_, vertices);
        std::fill(vertex_cell_.begin(), vertex_cell_.end(), kNoCell);
        if (params_.embedded || framed_) vertex_edge_.assign(vertices, kNoEdge);
    }
    // Chunk q is cells [q·grain, (q+1)·grain); each cell is classified
    // again (cheaper than keeping every placed vertex from the planning
    // pass: that buffer was the largest allocation after the volume).
    Stats s = parallel_reduce(
        params_.policy, chunks_.size(), 1, Stats{},
        [&](std::size_t b, std::size_t e) {
            Stats st;
            PlannedCell w;
            CellVertexPositions placed;
            const auto& pos = placed.pos;
            const auto& is_tie = placed.is_tie;
            const auto& sign_only = sign_determined_summaries();
            for (std::size_t q = b; q < e; ++q) {
                const ChunkOffsets& chunk = chunks_[q];
                const std::size_t c0 = q * kCellGrain;
                const std::size_t c1 =
                    std::min(c0 + kCellGrain, cells_.size());
                Neighbours near(*this);
                // The chunk's general cells in list order, as the plan
                // pass kept them.
                const CellTopology* kept = kept_topology_[q].data();
                for (std::size_t x = c0; x < c1; ++x) {
                    const ActiveCell& c = cells_[x];
                    classify(c, w,
                             sign_only[c.sign_case].valid ? nullptr : kept++);
                    place_cell(c, w, placed, st);
                    if (w.plan.triangle_count != c.inner_count ||
                        w.plan.vertex_count != c.vertex_count ||
                        w.topo.sign_case != c.sign_case)
                        throw std::logic_error(
                            "dual_contour: a cell's placement differs "
                            "from its plan");
                    for (unsigned left = kCutEdges[c.sign_case];
                         left != 0; left &= left - 1) {
                        const int e = std::countr_zero(left);
                        if (w.plan.edge_vertex[std::size_t(e)] !=
                            c.edge_vertex(e))
                            throw std::logic_error(
                                "dual_contour: a cell's edge vertices "
                                "differ from its plan");
                    }
                    for (int v = 0; v < w.plan.vertex_count; ++v) {
                        const std::size_t at =
                            c.first_vertex + std::size_t(v);
                        mesh.points_world[at] =
                            to_world(c, pos[std::size_t(v)]);
                        suspect_[at] =
                            is_tie[std::size_t(v)]
                                ? kTieVertex
                                : std::uint8_t(depth_in_cell(
                                                   pos[std::size_t(v)]) <
                                               kWeldDepth);
                        if (record_cells_)
                            vertex_cell_[at] = cell_id(c);
                    }
                    std::size_t t = chunk.first_triangle + c.first_triangle;
                    std::size_t u = chunk.first_quad + c.first_quad;
                    if (params_.embedded) {
                        write_edge_points(c, w, mesh, st);
                        for_each_embedded_face<true>(
                            c, w.plan.triangles.data(), near,
                            [&](const std::uint32_t* v, int n,
                                const Diamond* d) {
                                if (n == 3) {
                                    mesh.triangles[t++] = {v[0], v[1], v[2]};
                                } else {
                                    diamonds_[u] = *d;
                                    mesh.quads[u++] = {v[0], v[1], v[2], v[3]};
                                }
                            });
                    } else
                    for_each_face<true>(
                        c, w.plan.triangles.data(), near,
                        [&](const std::uint32_t* v, int n, bool is_fill) {
                            st.fill_polygons += is_fill;
                            if (n == 3)
                                mesh.triangles[t++] = {v[0], v[1], v[2]};
                            else
                                mesh.quads[u++] = {v[0], v[1], v[2], v[3]};
                        });
                    if (x + 1 == c1 &&
                        (t != chunk.first_triangle + chunk.triangles ||
                         u != chunk.first_quad + chunk.quads))
                        throw std::logic_error(
                            "dual_contour: a chunk's faces differ from "
                            "its count");
                }
            }
            return st;
        },
        [](Stats a, const Stats& b) { return a += b; });
    // The face passes are done: release the list before the clean-up.
    put_back(cells_, slot(&Buffers::cells));
    put_back(chunks_, slot(&Buffers::chunks));
    if (ws_)
        ws_->kept_topology = std::exchange(kept_topology_, {});
    else
        kept_topology_ = decltype(kept_topology_)();
    put_back(row_offset_, slot(&Buffers::row_offset));
    // Box crossings (serial: O(n²) edges at most).
    for (std::size_t b = 0; b < boundary_keys_.size(); ++b) {
        const std::uint64_t key = boundary_keys_[b];
        const int axis = int(key % 3);
        const std::uint64_t lin = key / 3;
        const long i = long(lin % std::uint64_t(sampler_.nx));
        const long j = long((lin / std::uint64_t(sampler_.nx)) %
                            std::uint64_t(sampler_.ny));
        const long k = long(lin / (std::uint64_t(sampler_.nx) *
                                   std::uint64_t(sampler_.ny)));
        const double v0 = sampler_(i, j, k) - params_.isovalue;
        const double v1 = sampler_(i + (axis == 0), j + (axis == 1),
                                   k + (axis == 2)) -
                          params_.isovalue;
        Eigen::Vector3d p{double(i + offset_.x()), double(j + offset_.y()),
                          double(k + offset_.z())};
        const double tb = edge_root(v0, v1);
        // At a sample equal to iso (tb = 0 or 1) the perturbed field's
        // crossing lies just off the sample, toward the negative end:
        // kept tie_depth_ off it, so that the crossings on the box
        // edges around that sample do not all land on it (counted as
        // tie vertices: |f − iso| ≤ tie_depth_·|v0 − v1| there).
        const double t = std::clamp(tb, tie_depth_, 1.0 - tie_depth_);
        s.tie_vertices += t != tb;
        p[axis] += t;
        mesh.points_world[cell_vertices_ + b] = view_.to_world(p);
        suspect_[cell_vertices_ + b] = tb == 0.0 || tb == 1.0;
        if (!vertex_edge_.empty())
            vertex_edge_[cell_vertices_ + b] = edge_id(i, j, k, axis);
    }
    return s;
}

}  // namespace isoray::detail
