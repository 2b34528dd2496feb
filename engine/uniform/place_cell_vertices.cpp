#include "engine/uniform/place_cell_vertices.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/cell/solve_cubic.h"
#include "engine/detail/cone_score.h"
#include "engine/detail/deferred.h"
#include "engine/detail/tie_depth.h"

namespace isoray::detail {

bool root_on_component(const CellValues& t, const TrilinearMonomials& m,
                       const CellTopology& topo, int comp,
                       const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       Eigen::Vector3d& out) {
    const CubicRoots roots = solve_cubic(segment_cubic(m, a, b), {});
    const CellComponent& cc = topo.components[std::size_t(comp)];
    double best = std::numeric_limits<double>::infinity();
    bool found = false;
    for (int r = 0; r < roots.count; ++r) {
        const double tr = roots.t[std::size_t(r)];
        const double lo = r == 0 ? 0.0 : roots.t[std::size_t(r - 1)];
        const double hi =
            r + 1 == roots.count ? 1.0 : roots.t[std::size_t(r + 1)];
        if (!(lo < tr && tr < hi)) continue;  // double root: no clean sides
        const int ra = region_at(topo, t, a + 0.5 * (lo + tr) * (b - a));
        const int rb = region_at(topo, t, a + 0.5 * (tr + hi) * (b - a));
        const bool matches =
            (ra == cc.positive_region && rb == cc.negative_region) ||
            (rb == cc.positive_region && ra == cc.negative_region);
        if (matches && std::abs(tr - 0.5) < best) {
            best = std::abs(tr - 0.5);
            out = a + tr * (b - a);
            found = true;
        }
    }
    return found;
}


bool root_on_shrunk_edge(const CellValues& t, const TrilinearMonomials& m,
                         const CellTopology& topo, int comp, int e, double h,
                         Eigen::Vector3d& out) {
    const Eigen::Vector3d centre(0.5, 0.5, 0.5);
    const Eigen::Vector3d p0 = corner_position(cube::kEdgeCorners[std::size_t(e)][0]);
    const Eigen::Vector3d p1 = corner_position(cube::kEdgeCorners[std::size_t(e)][1]);
    return root_on_component(t, m, topo, comp, p0 + h * (centre - p0),
                             p1 + h * (centre - p1), out);
}



namespace {

// Whether a corner lies below iso by less than the largest tie
// perturbation (relative values, kTieOffsetMax·max|T|).
bool near_tie_below(const CellValues& t) {
    const double band = kTieOffsetMax * value_scale(t);
    return std::any_of(t.begin(), t.end(),
                       [&](double x) { return x < 0.0 && x > -band; });
}
// Whether a corner is within kNearTie·max|T| of iso without equalling it:
// the surface then passes closer to that corner than is worth resolving
// exactly (a vertex there is treated as a tie vertex when shallow).
constexpr double kNearTie = 1e-9;
bool near_tie(const CellValues& t) {
    const double band = kNearTie * value_scale(t);
    return std::any_of(t.begin(), t.end(),
                       [&](double x) { return x != 0.0 && std::abs(x) < band; });
}

// Distance of a corner of triangle (a, b, c) to the line through the other
// two, taken at the longest side (twice the area over it), in the points'
// units.
double triangle_height(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, ac = c - a, bc = c - b;
    const double longest = std::max({ab.norm(), ac.norm(), bc.norm()});
    return longest > 0 ? ab.cross(ac).norm() / longest : 0.0;
}

// Triples of a cell's vertices of one component that lie on one line
// (height below kMinSeparation, cell units): at a tie the exact surface can
// hold straight segments, and a fan or pillow over vertices on one would be
// flat. (Vertices of different components share no face.)
using VertexTriple = std::array<std::int8_t, 3>;
constexpr int kMaxLineTriples = 8;
int collinear_triples(const std::array<Eigen::Vector3d, kMaxCellVertices>& p,
                      const CellVertexPlan& plan,
                      std::array<VertexTriple, kMaxLineTriples>& out) {
    const int n = plan.vertex_count;
    const auto component = [&](int v) {
        return plan.vertices[std::size_t(v)].component;
    };
    int found = 0;
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
            for (int c = b + 1; c < n; ++c)
                if (component(a) == component(b) && component(b) == component(c) &&
                    triangle_height(p[std::size_t(a)], p[std::size_t(b)],
                                    p[std::size_t(c)]) < kMinSeparation &&
                    found < kMaxLineTriples)
                    out[std::size_t(found++)] = {std::int8_t(a), std::int8_t(b),
                                                 std::int8_t(c)};
    return found;
}

// The deepest point of component `comp` among the roots on segments
// parallel to its cut edges, shrunk toward the cell centre by h; `p` is
// replaced only if a deeper point is found.
//
// The result is the first deepest candidate in for_each_component_point's
// order (edges, then h), but the candidates are visited h first: a root on
// the segment of shrink h lies h/2 from the two faces along its edge, so
// once a candidate deeper than h/2 is found no smaller h can win and those
// solves are skipped (most moved vertices stop after the h = 0.5 pass).
void move_inside(const CellValues& t, const TrilinearMonomials& m,
                 const CellTopology& topo, int comp, Eigen::Vector3d& p) {
    if (depth_in_cell(p) >= kMinDepth) return;
    constexpr std::array<double, 4> kShrink = {0.5, 0.35, 0.2, 0.1};
    // h/2 with room for the rounding of 1 − h/2 (cell units).
    constexpr double kBoundSlack = 1e-12;
    const std::uint16_t edges = topo.components[std::size_t(comp)].edge_mask;
    double best = depth_in_cell(p);
    int best_order = -1;  // e·4 + shrink index of the chosen candidate
    for (int h = 0; h < int(kShrink.size()); ++h) {
        const double shrink = kShrink[std::size_t(h)];
        if (0.5 * shrink + kBoundSlack < best) break;
        for (int e = 0; e < 12; ++e) {
            if (!((edges >> e) & 1)) continue;
            Eigen::Vector3d y = Eigen::Vector3d::Zero();  // written on success
            if (!root_on_shrunk_edge(t, m, topo, comp, e, shrink, y)) continue;
            const double d = depth_in_cell(y);
            const int order = e * int(kShrink.size()) + h;
            if (d > best || (d == best && best_order >= 0 && order < best_order))
                best = d, p = y, best_order = order;
        }
    }
}

// A tie piece can be a sliver along a cell edge or face, thinner than
// move_inside's shrinks reach. Moves p, a point of component `comp` closer
// than `depth` (cell units) to the cell's boundary, to the deepest root on
// the cut edges `edges` shrunk by 256, 64, 16 or 4 times `depth` (a root
// there lies at least half that from the faces along its edge), stopping at
// the first shrink that reaches `depth`.
void deepen_in_sliver(const CellValues& t, const TrilinearMonomials& m,
                      const CellTopology& topo, int comp, std::uint16_t edges,
                      double depth, Eigen::Vector3d& p) {
    double best = depth_in_cell(p);
    for (double k : {256.0, 64.0, 16.0, 4.0}) {
        if (best >= depth) return;
        const double shrink = k * depth;
        if (shrink > 0.5) continue;
        for (int e = 0; e < 12; ++e) {
            if (!((edges >> e) & 1)) continue;
            Eigen::Vector3d y = Eigen::Vector3d::Zero();  // written on success
            if (!root_on_shrunk_edge(t, m, topo, comp, e, shrink, y)) continue;
            const double d = depth_in_cell(y);
            if (d > best) best = d, p = y;
        }
    }
}

// Smallest area / (longest side)² over the fan triangles of a split
// one-loop component with centre position c.
double worst_fan_shape(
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
void reshape_fans(
    const PlannedCell& w, const TrilinearMonomials& m,
    std::array<Eigen::Vector3d, kMaxCellVertices>& pos) {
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
double inner_face_agreement(
    const PlannedCell& w, const TrilinearMonomials& m,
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

// `failed[v]`: no point of v's component could be found for it; v then
// holds a stand-in near the right place, off the surface. `pts`
// receives the cell's points (the caller's, reused cell after cell).
void place_exact(const PlannedCell& w, const PlaceCellVerticesParams& params,
                 std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
                         std::array<bool, kMaxCellVertices>& failed,
                         CellPoints& pts, PlaceCellVerticesStats& st) {
    failed = {};
    place_cell_points(w.corners, w.topo,
                      {.mode = params.placement,
                       .cell = 0,
                       .fit_cone = params.embedded,
                       .cone_min_depth = std::max(kConeMinDepth, 2.0 * params.tie_depth),
                       .spacing = params.spacing},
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
    Deferred<DiagonalCrossings> ring_of_cell;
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
                if (free && depth_in_cell(y) > best)
                    best = depth_in_cell(y), pos[std::size_t(v)] = y;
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
            const Eigen::Vector3d x = p0 + edge_root(t0, t1) * (p1 - p0);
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
                        if (d < best && depth_in_cell(y) > 0.0 &&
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
                    depth_in_cell(y) > 0.0 && is_free(y)) {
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
            const Eigen::Vector3d x = p0 + edge_root(t0, t1) * (p1 - p0);
            pos[std::size_t(v)] = x + 1e-3 * (centre - x);
        }
    }
    reshape_fans(w, m, pos);
}

}  // namespace

// Cell-local positions of a cell's planned vertices.
// Cell-local positions; where the exact surface piece of a cell has no
// interior point (a sample at iso: {f = iso} meets the cell only in a
// corner, edge or face), the vertex is placed on the symbolically
// perturbed surface f = iso − ε instead, ε = kTieOffset·max|T|, i.e. the
// tie convention "value = iso is positive" made geometric. Those
// vertices are within ε/|∇f| of the exact surface and strictly inside
// the cell, so neighbouring cells never share a position.
void place_cell_vertices(const PlannedCell& w, const PlaceCellVerticesParams& params,
                         CellVertexPositions& out, PlaceCellVerticesStats& st) {
    auto& pos = out.pos;
    auto& is_tie = out.is_tie;
    // Whole-array assignment, not fill(): GCC 12 turns a bool fill into
    // a byte loop, 24 iterations per cell.
    is_tie = {};
    std::array<bool, kMaxCellVertices> failed{};
    place_exact(w, params, pos, failed, out.points, st);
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
    // nearer its cell's boundary than params.tie_depth (float32 rounding would
    // put it on the boundary), and all of them if three of one component
    // lie on one line.
    const bool tie_like = has_tie || near_tie(w.values);
    // An embedded mesh's cones need every vertex inside its cell as the
    // file holds it: a surface passing nearer a sample than float32 can
    // resolve (iso 1/3 on float samples of 1/3: 1e-8 cells) is a tie
    // there too.
    const double shallow =
        tie_like || params.embedded ? params.tie_depth : kTieDepth;
    const int n = w.plan.vertex_count;
    std::array<bool, kMaxCellVertices> pending{};
    for (int v = 0; v < n; ++v)
        pending[std::size_t(v)] =
            depth_in_cell(pos[std::size_t(v)]) < shallow ||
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
    // pending vertex lies at least params.tie_depth inside its cell (and the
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
            PlannedCell p = w;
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
            if (!same_tie_topology(p.topo, w.topo))
                break;
            std::array<Eigen::Vector3d, kMaxCellVertices> q{};
            std::array<bool, kMaxCellVertices> q_failed{};
            PlaceCellVerticesStats ignored;
            place_exact(p, params, q, q_failed, out.points, ignored);
            met = true;
            for (int v = 0; v < n; ++v) {
                if (!needs_tie(v)) continue;
                const std::size_t u = std::size_t(v);
                if (!q_failed[u] && depth_in_cell(q[u]) > 0.0) {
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
                    if (depth_in_cell(q[u]) < params.tie_depth && edges != 0)
                        deepen_in_sliver(
                            p.values, trilinear_monomials(p.values), p.topo,
                            slot.component, edges, params.tie_depth, q[u]);
                    placed[u] = true;
                    pos[u] = q[u];
                    failed[u] = false;
                    is_tie[u] = true;
                }
                met &= placed[u] && depth_in_cell(pos[u]) >= params.tie_depth;
            }
            // The triples that were on one line must leave it by
            // kTieLineSteps float32 steps.
            for (int t = 0; t < lines; ++t) {
                const VertexTriple& l = line[std::size_t(t)];
                met &=
                    triangle_height(pos[std::size_t(l[0])],
                                    pos[std::size_t(l[1])],
                                    pos[std::size_t(l[2])]) >=
                    params.tie_depth * (kTieLineSteps / kTieFloatSteps);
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

// Fans and pillows of split components (saddle-shaped sheets of 3.2,
// 6.2 and the tunnels) fold over when their centre sits badly: move a
// centre to the point of its component, among the roots on segments
// parallel to its cut edges, that best aligns the inner faces with
// −∇f. Topology is untouched (same faces, another point on the same
// component, still exact).
void unfold_inner_faces(
    PlannedCell& w, std::array<Eigen::Vector3d, kMaxCellVertices>& pos) {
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
                bool free = depth_in_cell(y) >= kMinDepth;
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

}  // namespace isoray::detail
