// Step 5 of dual_contour.h, per cell: its vertices placed (place_cell_vertices), then for
// embedded meshes the pillows checked against each other and untangled,
// for plain meshes the inner faces unfolded.

#include "engine/uniform/detail/mesher.h"

namespace isoray::detail {

// Positions (cell-local) and inner faces of a classified cell.
// Embedded meshes: whether two triangles of the cell's pillows cross, at
// the coordinates they will be written with (float32 world). A
// connector, the edge between two loops' crossings, can lie on a face
// only where the face holds two contour segments: there both cells'
// triangles meet it only along the two chords, which it does not cross;
// it may lie on a low face only when the cell across holds no tube
// (true otherwise), so that two tubes never share one.
// Whether the cell across face f of c holds a multi-loop component.
bool Mesher::tube_across(const ActiveCell& c, int f) const {
    long i = c.i, j = c.j, k = c.k;
    (f / 2 == 0 ? i : f / 2 == 1 ? j : k) += (f % 2) ? 1 : -1;
    if (!grid_.contains(i, j, k)) return false;
    CellCorners corners;
    load(i, j, k, corners);
    const CellTopology topo = classify_cell(corners);
    for (int q = 0; q < topo.component_count; ++q)
        if (topo.components[std::size_t(q)].loop_count > 1) return true;
    return false;
}

// Whether cut edges e and f are joined by a contour segment on face g.
bool Mesher::is_segment(const CellTopology& topo, int g, int e, int f) {
    for (int l = 0; l < topo.loop_count; ++l) {
        const CellLoop& loop = topo.loops[std::size_t(l)];
        for (int i = 0; i < loop.edge_count; ++i) {
            const int a = loop.edges[std::size_t(i)];
            const int b = loop.edges[std::size_t((i + 1) % loop.edge_count)];
            if (loop.faces[std::size_t(i)] == g &&
                ((a == e && b == f) || (a == f && b == e)))
                return true;
        }
    }
    return false;
}

bool Mesher::pillows_cross(
    const ActiveCell& c, const PlannedCell& w,
    const std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
    const std::array<Eigen::Vector3d, 12>& crossing) const {
    const CellVertexPlan& plan = w.plan;
    // A connector on one of the cell's low faces: the cell across it may
    // be a tube that chose the same edge (one edge, four triangles).
    for (int t = 0; t < plan.triangle_count; ++t)
        for (int q = 0; q < 3; ++q) {
            const int x = plan.triangles[std::size_t(t)][std::size_t(q)];
            const int y = plan.triangles[std::size_t(t)][std::size_t((q + 1) % 3)];
            if (x < kEdgePoint || y < kEdgePoint) continue;
            const auto fx = edge_faces(x - kEdgePoint), fy = edge_faces(y - kEdgePoint);
            for (int f : fx)
                if (f % 2 == 0 && (f == fy[0] || f == fy[1]) &&
                    !is_segment(w.topo, f, x - kEdgePoint, y - kEdgePoint) &&
                    tube_across(c, f))
                    return true;
        }
    // The cell's triangles: its pillows, and in a cell with several
    // vertices the chord cones of its one-loop components.
    std::array<std::array<std::int8_t, 3>, kMaxCellTriangles> ids;
    int count = 0;
    for (int t = 0; t < plan.triangle_count; ++t)
        ids[std::size_t(count++)] = plan.triangles[std::size_t(t)];
    if (plan.vertex_count > 1)
        for (int v = 0; v < plan.vertex_count; ++v) {
            const CellVertexSlot& slot = plan.vertices[std::size_t(v)];
            if (slot.role != CellVertexRole::Component) continue;
            const CellComponent& comp =
                w.topo.components[std::size_t(slot.component)];
            const CellLoop& loop = w.topo.loops[std::size_t(comp.loops[0])];
            for (int i = 0; i < loop.edge_count; ++i)
                ids[std::size_t(count++)] = {
                    std::int8_t(v),
                    std::int8_t(kEdgePoint + loop.edges[std::size_t(i)]),
                    std::int8_t(kEdgePoint +
                                loop.edges[std::size_t((i + 1) % loop.edge_count)])};
        }
    // World coordinates as they are and as float32 files hold them.
    for (int pass = 0; pass < 2; ++pass) {
        std::array<std::array<Eigen::Vector3d, 3>, kMaxCellTriangles> tri;
        for (int t = 0; t < count; ++t)
            for (int q = 0; q < 3; ++q) {
                const int id = ids[std::size_t(t)][std::size_t(q)];
                const Eigen::Vector3d x = to_world(
                    c, id >= kEdgePoint ? crossing[std::size_t(id - kEdgePoint)]
                                        : pos[std::size_t(id)]);
                if (pass == 1)
                    tri[std::size_t(t)][std::size_t(q)] = detail::rounded_to_float32(x);
                else
                    tri[std::size_t(t)][std::size_t(q)] = x;
            }
        for (int t = 0; t < count; ++t)
            for (int u = 0; u < t; ++u) {
                const auto& a = ids[std::size_t(t)];
                const auto& b = ids[std::size_t(u)];
                std::array<int, 3> shared{-1, -1, -1};
                for (int i = 0; i < 3; ++i)
                    for (int j = 0; j < 3; ++j)
                        if (a[std::size_t(i)] == b[std::size_t(j)])
                            shared[std::size_t(i)] = j;
                if (triangles_intersect(tri[std::size_t(t)],
                                        tri[std::size_t(u)], shared))
                    return true;
            }
    }
    return false;
}

// Embedded meshes: moves the front and back centres of a cell whose
// pillows cross to the first pair of points of their component, from
// its diagonal crossings and the roots beside its cut edges, farthest
// apart first, that makes them embedded. At a near-tie the exact tube
// can be squeezed against the corners: then the points come from the
// field with the corners nearer iso than ε moved out to ±ε (the tie
// ladder's first pass, ε = 1e-8 … 1e-3·max|T|, the topology kept), and
// the centres are tie vertices (`moved_to_ties`). False if none does.
bool Mesher::untangle_pillows(
    const ActiveCell& c, PlannedCell& w,
    std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
    const std::array<Eigen::Vector3d, 12>& crossing, int& moved_to_ties) const {
    const auto try_field = [&](const CellValues& values,
                               const CellTopology& topo) {
        const TrilinearMonomials m = trilinear_monomials(values);
        const DiagonalCrossings ring = diagonal_crossings(values, topo);
        // One-loop components' vertices (cells with several): each in
        // turn to the first of its component's points, deepest first,
        // that leaves no crossing, if the cell still has one.
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
            if (s.role != CellVertexRole::Component) continue;
            if (!pillows_cross(c, w, pos, crossing)) return true;
            constexpr int kMaxCandidates = 24;
            std::array<std::pair<double, Eigen::Vector3d>, kMaxCandidates> cand;
            int n = 0;
            const auto offer = [&](const Eigen::Vector3d& y) {
                if (n == kMaxCandidates || depth_in_cell(y) < tie_depth_) return;
                cand[std::size_t(n++)] = {-depth_in_cell(y), y};
            };
            for (int q = 0; q < ring.count; ++q)
                if (ring.crossings[std::size_t(q)].component == s.component)
                    offer(ring.crossings[std::size_t(q)].p_local);
            for_each_component_point(values, m, topo, s.component,
                                     {0.5, 0.3, 0.15}, offer);
            std::stable_sort(cand.begin(), cand.begin() + n,
                             [](const auto& a, const auto& b) {
                                 return a.first < b.first;
                             });
            const Eigen::Vector3d kept = pos[std::size_t(v)];
            bool done = false;
            for (int q = 0; q < n && !done; ++q) {
                pos[std::size_t(v)] = cand[std::size_t(q)].second;
                done = !pillows_cross(c, w, pos, crossing);
            }
            if (!done) pos[std::size_t(v)] = kept;
        }
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
            if (s.role != CellVertexRole::Front) continue;
            const int back = v + 1;  // plan order: front, then back
            constexpr int kMaxCandidates = 24;
            std::array<Eigen::Vector3d, kMaxCandidates> cand;
            int n = 0;
            const auto offer = [&](const Eigen::Vector3d& y) {
                if (n == kMaxCandidates || depth_in_cell(y) < tie_depth_) return;
                for (int q = 0; q < n; ++q)
                    if ((cand[std::size_t(q)] - y).norm() < 1e-3) return;
                cand[std::size_t(n++)] = y;
            };
            for (int q = 0; q < ring.count; ++q)
                if (ring.crossings[std::size_t(q)].component == s.component)
                    offer(ring.crossings[std::size_t(q)].p_local);
            for_each_component_point(values, m, topo, s.component,
                                     {0.5, 0.3, 0.15}, offer);
            std::array<std::pair<double, int>, kMaxCandidates * kMaxCandidates>
                order;
            int pairs = 0;
            for (int a = 0; a < n; ++a)
                for (int b = 0; b < n; ++b)
                    if (a != b)
                        order[std::size_t(pairs++)] = {
                            -(cand[std::size_t(a)] - cand[std::size_t(b)])
                                 .squaredNorm(),
                            a * kMaxCandidates + b};
            std::sort(order.begin(), order.begin() + pairs);
            bool done = false;
            for (int q = 0; q < pairs && !done; ++q) {
                const int a = order[std::size_t(q)].second / kMaxCandidates;
                const int b = order[std::size_t(q)].second % kMaxCandidates;
                pos[std::size_t(v)] = cand[std::size_t(a)];
                pos[std::size_t(back)] = cand[std::size_t(b)];
                build_inner_faces(w.topo, pos, w.plan, &crossing);
                done = !pillows_cross(c, w, pos, crossing);
            }
            if (!done) return false;
        }
        return !pillows_cross(c, w, pos, crossing);
    };
    if (try_field(w.values, w.topo)) return true;
    const double scale = value_scale(w.values);
    for (double rel = kTieOffset; rel <= kTieOffsetMax * 1.0000001; rel *= 10) {
        const double eps = rel * scale;
        PlannedCell p = w;
        bool moved = false;
        for (int q = 0; q < 8; ++q) {
            const double x = w.values[std::size_t(q)];
            if (x < eps && x > -eps) {
                p.corners.value[std::size_t(q)] =
                    w.corners.isovalue + (x < 0.0 ? -eps : eps);
                moved = true;
            }
        }
        if (!moved) continue;
        p.values = relative_values(p.corners);
        classify_cell(p.corners, p.topo);
        if (!same_tie_topology(p.topo, w.topo))
            break;
        if (try_field(p.values, p.topo)) {
            moved_to_ties = w.plan.vertex_count;
            return true;
        }
    }
    return false;
}

void Mesher::place_cell(const ActiveCell& c, PlannedCell& w, CellVertexPositions& out,
                        Stats& st) const {
    PlaceCellVerticesStats placed;
    place_cell_vertices(w,
                        {.placement = params_.placement,
                         .embedded = params_.embedded,
                         .tie_depth = tie_depth_,
                         .spacing = view_.geometry.spacing_world},
                        out, placed);
    st += placed;
    auto& pos = out.pos;
    const auto& is_tie = out.is_tie;
    if (params_.embedded) {
        // Pillows run over the edge crossings; nothing else is inner.
        // A cell with several vertices has its cones and pillows checked
        // against each other.
        if (w.plan.split_components == 0) w.plan.triangle_count = 0;
        if (w.plan.split_components > 0 || w.plan.vertex_count > 1) {
            std::array<Eigen::Vector3d, 12> crossing{};
            for (unsigned left = w.topo.cut_edges; left != 0; left &= left - 1) {
                const int e = std::countr_zero(left);
                bool clamped = false;
                crossing[std::size_t(e)] = edge_crossing(w.values, e, clamped);
            }
            if (w.plan.split_components > 0)
                build_inner_faces(w.topo, pos, w.plan, &crossing);
            if (pillows_cross(c, w, pos, crossing)) {
                const auto kept = pos;
                ++st.tangled_pillows;
                int moved_to_ties = 0;
                const bool untangled = untangle_pillows(c, w, pos, crossing,
                                                        moved_to_ties);
                st.tie_vertices += std::size_t(moved_to_ties);
                if (!untangled) {
                    ++st.tangled_pillows_left;
                    pos = kept;
                    if (w.plan.split_components > 0)
                        build_inner_faces(w.topo, pos, w.plan, &crossing);
                }
            }
        }
        st.inner_triangles += w.plan.triangle_count;
        st.inconsistent_loops += w.plan.inconsistent_loops;
        return;
    }
    build_inner_faces(w.topo, pos, w.plan);
    // Cells touching a tie keep their placement: its vertices were
    // chosen to stay apart at the ε scale.
    if (std::none_of(is_tie.begin(),
                     is_tie.begin() + w.plan.vertex_count,
                     [](bool x) { return x; }) &&
        std::none_of(w.values.begin(), w.values.end(),
                     [](double x) { return x == 0.0; }))
        unfold_inner_faces(w, pos);
    st.inner_triangles += w.plan.triangle_count;
    st.inconsistent_loops += w.plan.inconsistent_loops;
}

// The crossing on cut edge e of a cell with relative values `t`,
// cell-local: exact (f is linear along the edge), kept tie_depth_ off
// the edge's ends so that the crossings around a sample at iso stay
// apart (as the box crossings are); `clamped` says it was moved.
Eigen::Vector3d Mesher::edge_crossing(const CellValues& t, int e,
                                      bool& clamped) const {
    const auto& ends = cube::kEdgeCorners[std::size_t(e)];
    const double t0 = t[std::size_t(ends[0])], t1 = t[std::size_t(ends[1])];
    const double x = edge_root(t0, t1);
    const double y = std::clamp(x, tie_depth_, 1.0 - tie_depth_);
    clamped = y != x;
    const auto& o = cube::kCornerOffset[std::size_t(ends[0])];
    Eigen::Vector3d p{double(o[0]), double(o[1]), double(o[2])};
    p[cube::kEdgeAxis[std::size_t(e)]] += y;
    return p;
}

}  // namespace isoray::detail
