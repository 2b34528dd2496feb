// Pass 4, per cell: its vertices' positions on the exact surface (with the
// tie ladder), and for embedded meshes the pillows untangled.

#include "engine/uniform/detail/mesher.h"

namespace isoray::detail {

// Cell-local positions of a cell's planned vertices.
// Cell-local positions; where the exact surface piece of a cell has no
// interior point (a sample at iso: {f = iso} meets the cell only in a
// corner, edge or face), the vertex is placed on the symbolically
// perturbed surface f = iso − ε instead, ε = kTieOffset·max|T|, i.e. the
// tie convention "value = iso is positive" made geometric. Those
// vertices are within ε/|∇f| of the exact surface and strictly inside
// the cell, so neighbouring cells never share a position.
void Mesher::place(const CellWork& w, CellPlacement& out, Stats& st) const {
    auto& pos = out.pos;
    auto& is_tie = out.is_tie;
    // Whole-array assignment, not fill(): GCC 12 turns a bool fill into
    // a byte loop, 24 iterations per cell.
    is_tie = {};
    std::array<bool, kMaxCellVertices> failed{};
    place_exact(w, pos, failed, out.points, st);
    // A piece whose positive side holds only samples at iso bounds no
    // volume: flag its vertices so the mesh piece can be recognised.
    // (Every region holds a corner, so without a sample at iso there
    // is none.)
    std::array<bool, kMaxComponents> zero_volume{};
    const bool has_tie = std::any_of(w.values.begin(), w.values.end(),
                                     [](double x) { return x == 0.0; });
    for (int c = 0; has_tie && c < w.topo.component_count; ++c) {
        bool only_ties = true;
        for (int q = 0; q < 8; ++q)
            if (w.topo.corner_region[std::size_t(q)] ==
                    w.topo.components[std::size_t(c)].positive_region &&
                w.values[std::size_t(q)] != 0.0)
                only_ties = false;
        zero_volume[std::size_t(c)] = only_ties;
    }
    // Pending: vertices to place on the perturbed surface. Without a
    // sample at or near iso, those the exact surface could not give a
    // point inside the cell; in a cell with one, also every vertex
    // nearer its cell's boundary than tie_depth_ (float32 rounding would
    // put it on the boundary), and all of them if three of one component
    // lie on one line.
    const bool tie_like = has_tie || near_tie(w.values);
    // An embedded mesh's cones need every vertex inside its cell as the
    // file holds it: a surface passing nearer a sample than float32 can
    // resolve (iso 1/3 on float samples of 1/3: 1e-8 cells) is a tie
    // there too.
    const double shallow =
        tie_like || params_.embedded ? tie_depth_ : kTieDepth;
    const int n = w.plan.vertex_count;
    std::array<bool, kMaxCellVertices> pending{};
    for (int v = 0; v < n; ++v)
        pending[std::size_t(v)] =
            depth_inside(pos[std::size_t(v)]) < shallow ||
            failed[std::size_t(v)];
    std::array<VertexTriple, kMaxLineTriples> line{};
    // Straight segments in the surface also appear where iso is at (or
    // within rounding of) a saddle value, with no sample at iso.
    const int lines = n >= 3 ? collinear_triples(pos, w.plan, line) : 0;
    if (lines > 0) std::fill_n(pending.begin(), n, true);
    const auto needs_tie = [&](int v) { return pending[std::size_t(v)]; };
    bool any = false;
    for (int v = 0; v < n; ++v) {
        is_tie[std::size_t(v)] =
            zero_volume[std::size_t(w.plan.vertices[std::size_t(v)].component)];
        any |= needs_tie(v);
    }
    const auto failures = [&] {
        return std::size_t(std::count(failed.begin(), failed.begin() + n, true));
    };
    if (!any) {
        st.attachment_fallbacks += failures();
        return;
    }
    // Escalate ε, by factors of 10 from kTieOffset up to kTieOffsetMax,
    // while the perturbed cell keeps the tie topology, until every
    // pending vertex lies at least tie_depth_ inside its cell (and the
    // triples that were on one line are kTieLineSteps float32 steps off
    // it): then no float32 rounding of the written file can make two
    // vertices coincide or a face around them collapse. A pending vertex
    // takes its placement at the largest ε tried that found one, so the
    // smallest ε meeting the goal.
    //
    // The perturbation lowers the isovalue (iso − ε), which keeps a
    // sample at iso positive. A cell with no sample at iso but one just
    // below it (a near-tie, closer than ε) would change topology at the
    // first step; there ε raises it instead (iso + ε), away from that
    // sample, and nothing else in the cell changes sign.
    std::array<bool, kMaxCellVertices> placed{};
    bool met = false;
    // Without a sample at iso, if the first direction places nothing
    // (an isovalue just above a saddle value changes topology at once),
    // the other is tried.
    //
    // Pass −1 comes first: only the corners nearer iso than ε move, out
    // to ±ε, each keeping its sign (a sample at iso to +ε, iso − 0⁺).
    // No corner changes sign, so ε can grow past a sample just beside
    // iso (a tie at 0 next to samples of −1 and 11886). If that does
    // not meet the goal, its placements are undone and the whole cell
    // is shifted instead.
    const bool raised = !has_tie && near_tie_below(w.values);
    const auto pos0 = pos;
    const auto failed0 = failed;
    const auto is_tie0 = is_tie;
    for (int pass = -1; pass < (has_tie ? 1 : 2) && !met; ++pass) {
        if (pass == 0) pos = pos0, failed = failed0, is_tie = is_tie0, placed = {};
        if (pass == 1 && std::any_of(placed.begin(), placed.begin() + n,
                                     [](bool x) { return x; }))
            break;
        const double sign = (raised != (pass == 1)) ? -1.0 : 1.0;
        for (double rel = kTieOffset;
             rel <= kTieOffsetMax * 1.0000001 && !met; rel *= 10) {
            CellWork p = w;
            const double eps = rel * value_scale(w.values);
            if (pass < 0) {
                for (int c = 0; c < 8; ++c) {
                    const double x = w.values[std::size_t(c)];
                    if (x < eps && x > -eps)
                        p.corners.value[std::size_t(c)] =
                            w.corners.isovalue + (x < 0.0 ? -eps : eps);
                }
            } else {
                for (double& x : p.corners.value) x += sign * eps;
            }
            p.values = relative_values(p.corners);
            classify_cell(p.corners, p.topo);
            if (p.topo.component_count != w.topo.component_count ||
                p.topo.corner_region != w.topo.corner_region ||
                p.topo.edge_component != w.topo.edge_component ||
                p.topo.loop_count != w.topo.loop_count)
                break;
            std::array<Eigen::Vector3d, kMaxCellVertices> q{};
            std::array<bool, kMaxCellVertices> q_failed{};
            Stats ignored;
            place_exact(p, q, q_failed, out.points, ignored);
            met = true;
            for (int v = 0; v < n; ++v) {
                if (!needs_tie(v)) continue;
                const std::size_t u = std::size_t(v);
                if (!q_failed[u] && depth_inside(q[u]) > 0.0) {
                    // A component point may move to any of its cut edges,
                    // an attachment only along its own.
                    const CellVertexSlot& slot = w.plan.vertices[u];
                    const std::uint16_t edges =
                        slot.role == CellVertexRole::Component
                            ? p.topo.components[std::size_t(slot.component)]
                                  .edge_mask
                        : slot.role == CellVertexRole::Attachment
                            ? std::uint16_t(1u << slot.edge)
                            : std::uint16_t(0);
                    if (depth_inside(q[u]) < tie_depth_ && edges != 0)
                        deepen_in_sliver(
                            p.values, trilinear_monomials(p.values), p.topo,
                            slot.component, edges, tie_depth_, q[u]);
                    placed[u] = true;
                    pos[u] = q[u];
                    failed[u] = false;
                    is_tie[u] = true;
                }
                met &= placed[u] && depth_inside(pos[u]) >= tie_depth_;
            }
            // The triples that were on one line must leave it by
            // kTieLineSteps float32 steps.
            for (int t = 0; t < lines; ++t) {
                const VertexTriple& l = line[std::size_t(t)];
                met &=
                    triangle_height(pos[std::size_t(l[0])],
                                    pos[std::size_t(l[1])],
                                    pos[std::size_t(l[2])]) >=
                    tie_depth_ * (kTieLineSteps / detail::kTieFloatSteps);
            }
        }
    }
    // A pending vertex that no ε placed keeps its exact position, too
    // near the boundary or on a line: it is shallow as well.
    for (int v = 0; v < n; ++v) {
        const bool tie = placed[std::size_t(v)];
        st.tie_vertices += tie;
        st.shallow_tie_vertices += tie ? !met : needs_tie(v);
    }
    st.attachment_fallbacks += failures();
}

// `failed[v]`: no point of v's component could be found for it; v then
// holds a stand-in near the right place, off the surface. `pts`
// receives the cell's points (the caller's, reused cell after cell).
void Mesher::place_exact(const CellWork& w,
                         std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
                         std::array<bool, kMaxCellVertices>& failed,
                         CellPoints& pts, Stats& st) const {
    failed = {};
    place_cell_points(w.corners, w.topo,
                      {.mode = params_.placement,
                       .cell = 0,
                       .fit_cone = params_.embedded,
                       .cone_min_depth = std::max(detail::kConeMinDepth, 2.0 * tie_depth_),
                       .spacing = view_.geometry.spacing_world},
                      pts);
    st.placement_fallbacks += std::size_t(pts.stats.projected_fallbacks +
                                          pts.stats.p6_fallbacks);
    st.cone_refits += std::size_t(pts.stats.cone_refits);
    const TrilinearMonomials m = trilinear_monomials(w.values);
    // Eigen vectors are not zeroed by {}: a component without a point
    // (possible on a perturbed tie cell) must read a defined stand-in
    // and be flagged failed, not take whatever the stack held.
    std::array<Eigen::Vector3d, kMaxComponents> anchor;
    anchor.fill(Eigen::Vector3d::Constant(0.5));
    std::array<bool, kMaxComponents> has_anchor{};
    // A cone-fit point is already deep enough for its cone.
    std::array<bool, kMaxComponents> anchor_fit{};
    for (int p = 0; p < pts.count; ++p) {
        const CellPoint& cp = pts.points[std::size_t(p)];
        if (cp.component < 0 || has_anchor[std::size_t(cp.component)])
            continue;
        anchor[std::size_t(cp.component)] = cp.p_local;
        has_anchor[std::size_t(cp.component)] = true;
        anchor_fit[std::size_t(cp.component)] = cp.is_cone_fit;
    }
    // Rings of multi-loop components, for their pillow centres.
    // (Computed on first use: it is rare, and the struct is 1 KB.)
    detail::Deferred<DiagonalCrossings> ring_of_cell;
    for (int v = 0; v < w.plan.vertex_count; ++v) {
        const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
        const int comp = s.component;
        switch (s.role) {
            case CellVertexRole::Component:
                pos[std::size_t(v)] = anchor[std::size_t(comp)];
                if (!has_anchor[std::size_t(comp)]) {
                    failed[std::size_t(v)] = true;
                    break;
                }
                if (!anchor_fit[std::size_t(comp)])
                    move_inside(w.values, m, w.topo, comp, pos[std::size_t(v)]);
                break;
            case CellVertexRole::Front:
            case CellVertexRole::Back: {
                const DiagonalCrossings& ring = ring_of_cell.get_or_build(
                    [&] { return diagonal_crossings(w.values, w.topo); });
                // The two crossings of the component farthest apart:
                // opposite sides of the tube.
                int bi = -1, bj = -1;
                double best = -1;
                for (int a = 0; a < ring.count; ++a)
                    for (int b = a + 1; b < ring.count; ++b) {
                        const auto& pa = ring.crossings[std::size_t(a)];
                        const auto& pb = ring.crossings[std::size_t(b)];
                        if (pa.component != comp || pb.component != comp)
                            continue;
                        const double d =
                            (pa.p_local - pb.p_local).squaredNorm();
                        if (d > best) best = d, bi = a, bj = b;
                    }
                if (bi < 0) {
                    failed[std::size_t(v)] = true;
                    pos[std::size_t(v)] = anchor[std::size_t(comp)];
                } else {
                    pos[std::size_t(v)] =
                        ring.crossings[std::size_t(
                                           s.role == CellVertexRole::Front
                                               ? bi
                                               : bj)]
                            .p_local;
                }
                move_inside(w.values, m, w.topo, comp, pos[std::size_t(v)]);
                break;
            }
            case CellVertexRole::Attachment:
                break;
        }
    }
    // Centre vertices of different components can meet where a body or
    // face saddle lies exactly at iso (the components touch there): move
    // a later one to the deepest other point of its component.
    for (int v = 1; v < w.plan.vertex_count; ++v) {
        const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
        if (s.role == CellVertexRole::Attachment) continue;
        bool clash = false;
        for (int u = 0; u < v; ++u)
            clash |= w.plan.vertices[std::size_t(u)].role !=
                         CellVertexRole::Attachment &&
                     (pos[std::size_t(u)] - pos[std::size_t(v)]).norm() < kMinSeparation;
        if (!clash) continue;
        double best = -1.0;
        for_each_component_point(
            w.values, m, w.topo, s.component, {0.5, 0.35, 0.2, 0.1, 0.05},
            [&](const Eigen::Vector3d& y) {
                bool free = true;
                for (int u = 0; u < v; ++u)
                    free &= (pos[std::size_t(u)] - y).norm() >= kMinSeparation;
                if (free && depth_inside(y) > best)
                    best = depth_inside(y), pos[std::size_t(v)] = y;
            });
        if (best < 0) failed[std::size_t(v)] = true;
    }
    // Attachments: the crossing of the cut edge moved into the cell. The
    // edge shrunk toward the cell centre by a fraction h is a segment
    // parallel to it; for h → 0 it meets the surface once, near the edge
    // crossing and on the same component, so h is halved until its root
    // has the component's two regions on its sides.
    for (int v = 0; v < w.plan.vertex_count; ++v) {
        const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
        if (s.role != CellVertexRole::Attachment) continue;
        const int e = s.edge;
        const Eigen::Vector3d p0 =
            corner_position(cube::kEdgeCorners[std::size_t(e)][0]);
        const Eigen::Vector3d p1 =
            corner_position(cube::kEdgeCorners[std::size_t(e)][1]);
        const Eigen::Vector3d centre(0.5, 0.5, 0.5);
        bool ok = false;
        // Thin features (a corner barely across iso) need h down to the
        // scale of the feature; 40 halvings reach 1e-13.
        // Vertices of one cell must not coincide (two attachments may
        // find the same point where the surface pinches toward a tie).
        const auto is_free = [&](const Eigen::Vector3d& y) {
            for (int u = 0; u < w.plan.vertex_count; ++u) {
                if (u == v) continue;
                const bool placed =
                    w.plan.vertices[std::size_t(u)].role !=
                        CellVertexRole::Attachment ||
                    u < v;
                if (placed && (pos[std::size_t(u)] - y).norm() < kMinSeparation)
                    return false;
            }
            return true;
        };
        for (double h = 0.25; h > 1e-13 && !ok; h *= 0.5) {
            Eigen::Vector3d y = Eigen::Vector3d::Zero();  // written on success
            ok = root_on_shrunk_edge(w.values, m, w.topo, s.component, e,
                                     h, y) &&
                 is_free(y);
            if (ok) pos[std::size_t(v)] = y;
        }
        // A surface that meets the edge only at a corner (a sample at
        // iso) is not crossed by any parallel segment: take the point of
        // the component nearest to the edge crossing among the roots on
        // segments between its positive and negative corners.
        if (!ok) {
            const double t0 = w.values[std::size_t(
                             cube::kEdgeCorners[std::size_t(e)][0])],
                         t1 = w.values[std::size_t(
                             cube::kEdgeCorners[std::size_t(e)][1])];
            const Eigen::Vector3d x = p0 + t0 / (t0 - t1) * (p1 - p0);
            const CellComponent& cc =
                w.topo.components[std::size_t(s.component)];
            double best = std::numeric_limits<double>::infinity();
            for (int qa = 0; qa < 8; ++qa) {
                if (w.topo.corner_region[std::size_t(qa)] != cc.positive_region)
                    continue;
                for (int qb = 0; qb < 8; ++qb) {
                    if (w.topo.corner_region[std::size_t(qb)] !=
                        cc.negative_region)
                        continue;
                    for (double h : {0.02, 0.1, 0.25}) {
                        const Eigen::Vector3d a =
                            corner_position(qa) +
                            h * (centre - corner_position(qa));
                        const Eigen::Vector3d b =
                            corner_position(qb) +
                            h * (centre - corner_position(qb));
                        Eigen::Vector3d y = Eigen::Vector3d::Zero();  // written on success
                        if (!root_on_component(w.values, m, w.topo,
                                               s.component, a, b, y))
                            continue;
                        const double d = (y - x).squaredNorm();
                        if (d < best && depth_inside(y) > 0.0 &&
                            is_free(y)) {
                            best = d;
                            pos[std::size_t(v)] = y;
                            ok = true;
                        }
                    }
                }
            }
        }
        // Last, for pieces only ε thin (ties under the perturbation):
        // from the edge's positive corner toward points between the
        // centre and its negative corner, distinct per edge.
        if (!ok) {
            const int c0 = cube::kEdgeCorners[std::size_t(e)][0];
            const int c1 = cube::kEdgeCorners[std::size_t(e)][1];
            const bool first_positive = w.values[std::size_t(c0)] >= 0.0;
            const Eigen::Vector3d pos_corner =
                corner_position(first_positive ? c0 : c1);
            const Eigen::Vector3d neg_corner =
                corner_position(first_positive ? c1 : c0);
            for (double f : {0.5, 0.25, 0.75, 0.0}) {
                Eigen::Vector3d y = Eigen::Vector3d::Zero();  // written on success
                const Eigen::Vector3d target = centre + f * (neg_corner - centre);
                if (root_on_component(w.values, m, w.topo, s.component,
                                      pos_corner, target, y) &&
                    depth_inside(y) > 0.0 && is_free(y)) {
                    pos[std::size_t(v)] = y;
                    ok = true;
                    break;
                }
            }
        }
        if (!ok) {
            failed[std::size_t(v)] = true;
            const double t0 = w.values[std::size_t(
                             cube::kEdgeCorners[std::size_t(e)][0])],
                         t1 = w.values[std::size_t(
                             cube::kEdgeCorners[std::size_t(e)][1])];
            const Eigen::Vector3d x = p0 + t0 / (t0 - t1) * (p1 - p0);
            pos[std::size_t(v)] = x + 1e-3 * (centre - x);
        }
    }
    reshape_fans(w, m, pos);
}

// Smallest area / (longest side)² over the fan triangles of a split
// one-loop component with centre position c.
double Mesher::worst_fan_shape(
    const CellTopology& topo, const CellLoop& loop, const CellVertexPlan& plan,
    const std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
    const Eigen::Vector3d& c) {
    (void)topo;
    double worst = std::numeric_limits<double>::infinity();
    for (int i = 0; i < loop.edge_count; ++i) {
        const Eigen::Vector3d& a = pos[std::size_t(
            plan.edge_vertex[std::size_t(loop.edges[std::size_t(i)])])];
        const Eigen::Vector3d& b = pos[std::size_t(plan.edge_vertex[std::size_t(
            loop.edges[std::size_t((i + 1) % loop.edge_count)])])];
        const double longest2 = std::max(
            {(a - b).squaredNorm(), (a - c).squaredNorm(), (b - c).squaredNorm()});
        const double area = 0.5 * (a - c).cross(b - c).norm();
        worst = std::min(worst, longest2 > 0 ? area / longest2 : 0.0);
    }
    return worst;
}

// Where the surface contains a line through the fan centre (symmetric
// ties), centre and attachments can be collinear; then pick the point of
// the component that makes the best-shaped fan.
void Mesher::reshape_fans(
    const CellWork& w, const TrilinearMonomials& m,
    std::array<Eigen::Vector3d, kMaxCellVertices>& pos) const {
    constexpr double kFlatFan = 1e-6;  // area / longest² of a fan triangle
    for (int v = 0; v < w.plan.vertex_count; ++v) {
        const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
        if (s.role != CellVertexRole::Component) continue;
        const CellComponent& cc = w.topo.components[std::size_t(s.component)];
        if (cc.loop_count != 1) continue;
        const CellLoop& loop = w.topo.loops[std::size_t(cc.loops[0])];
        if (w.plan.edge_vertex[std::size_t(loop.edges[0])] == v) continue;  // simple
        double best = worst_fan_shape(w.topo, loop, w.plan, pos, pos[std::size_t(v)]);
        if (best >= kFlatFan) continue;
        for_each_component_point(
            w.values, m, w.topo, s.component, {0.5, 0.4, 0.3, 0.2},
            [&](const Eigen::Vector3d& y) {
                const double shape =
                    worst_fan_shape(w.topo, loop, w.plan, pos, y);
                if (shape > best) best = shape, pos[std::size_t(v)] = y;
            });
    }
}

// Orientation agreement of a split component's inner faces with the
// field: the smallest cos(normal, −∇f) over its triangles (1 is ideal,
// < 0 means a fan triangle is folded over).
double Mesher::inner_face_agreement(
    const CellWork& w, const TrilinearMonomials& m,
    const std::array<Eigen::Vector3d, kMaxCellVertices>& pos, int component) {
    double worst = 1.0;
    for (int t = 0; t < w.plan.triangle_count; ++t) {
        const auto& tri = w.plan.triangles[std::size_t(t)];
        if (w.plan.vertices[std::size_t(tri[0])].component != component)
            continue;
        const Eigen::Vector3d& a = pos[std::size_t(tri[0])];
        const Eigen::Vector3d& b = pos[std::size_t(tri[1])];
        const Eigen::Vector3d& c = pos[std::size_t(tri[2])];
        // A flat triangle (a centre moved onto a line through two
        // attachments, as a straight segment of the surface allows) is
        // as bad as a folded one: its normal is rounding.
        if (triangle_height(a, b, c) < kMinSeparation) return -1.0;
        const Eigen::Vector3d n = (b - a).cross(c - a);
        const Eigen::Vector3d g = -trilinear_gradient(m, (a + b + c) / 3.0);
        const double d = n.norm() * g.norm();
        worst = std::min(worst, d > 0 ? n.dot(g) / d : -1.0);
    }
    return worst;
}

// Fans and pillows of split components (saddle-shaped sheets of 3.2,
// 6.2 and the tunnels) fold over when their centre sits badly: move a
// centre to the point of its component, among the roots on segments
// parallel to its cut edges, that best aligns the inner faces with
// −∇f. Topology is untouched (same faces, another point on the same
// component, still exact).
void Mesher::unfold_inner_faces(
    CellWork& w, std::array<Eigen::Vector3d, kMaxCellVertices>& pos) const {
    if (w.plan.split_components == 0) return;
    constexpr double kGoodAgreement = 0.3;  // cos of ~73°
    const TrilinearMonomials m = trilinear_monomials(w.values);
    for (int v = 0; v < w.plan.vertex_count; ++v) {
        const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
        if (s.role == CellVertexRole::Attachment) continue;
        // Simple components have no inner faces.
        bool split = false;
        for (int u = 0; u < w.plan.vertex_count; ++u)
            split |= w.plan.vertices[std::size_t(u)].component == s.component &&
                     w.plan.vertices[std::size_t(u)].role ==
                         CellVertexRole::Attachment;
        if (!split) continue;
        double best = inner_face_agreement(w, m, pos, s.component);
        if (best >= kGoodAgreement) continue;
        Eigen::Vector3d chosen = pos[std::size_t(v)];
        for_each_component_point(
            w.values, m, w.topo, s.component, {0.5, 0.4, 0.3, 0.2},
            [&](const Eigen::Vector3d& y) {
                bool free = depth_inside(y) >= kMinDepth;
                for (int u = 0; u < w.plan.vertex_count && free; ++u)
                    free = u == v ||
                           (pos[std::size_t(u)] - y).norm() >= kMinSeparation;
                if (!free) return;
                pos[std::size_t(v)] = y;
                build_inner_faces(w.topo, pos, w.plan);
                const double a = inner_face_agreement(w, m, pos, s.component);
                if (a > best) best = a, chosen = y;
            });
        pos[std::size_t(v)] = chosen;
        build_inner_faces(w.topo, pos, w.plan);
    }
}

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
    const ActiveCell& c, const CellWork& w,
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
    const ActiveCell& c, CellWork& w,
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
                if (n == kMaxCandidates || depth_inside(y) < tie_depth_) return;
                cand[std::size_t(n++)] = {-depth_inside(y), y};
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
                if (n == kMaxCandidates || depth_inside(y) < tie_depth_) return;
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
        CellWork p = w;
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
        if (p.topo.component_count != w.topo.component_count ||
            p.topo.corner_region != w.topo.corner_region ||
            p.topo.edge_component != w.topo.edge_component ||
            p.topo.loop_count != w.topo.loop_count)
            break;
        if (try_field(p.values, p.topo)) {
            moved_to_ties = w.plan.vertex_count;
            return true;
        }
    }
    return false;
}

void Mesher::place_cell(const ActiveCell& c, CellWork& w, CellPlacement& out,
                        Stats& st) const {
    place(w, out, st);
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
    const double x = t0 / (t0 - t1);
    const double y = std::clamp(x, tie_depth_, 1.0 - tie_depth_);
    clamped = y != x;
    const auto& o = cube::kCornerOffset[std::size_t(ends[0])];
    Eigen::Vector3d p{double(o[0]), double(o[1]), double(o[2])};
    p[cube::kEdgeAxis[std::size_t(e)]] += y;
    return p;
}

}  // namespace isoray::detail
