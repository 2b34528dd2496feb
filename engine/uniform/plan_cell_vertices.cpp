#include "engine/uniform/plan_cell_vertices.h"

#include <algorithm>

namespace isoray {
namespace {

// Position of a cell in the ring of four cells around one of its edges,
// counter-clockwise around the edge's axis a in the (b, c) = (a+1, a+2)
// plane: offsets (−1,−1), (0,−1), (0,0), (−1,0) of the cell relative to the
// edge line.
int ring_index(int ob, int oc) {
    if (ob == -1 && oc == -1) return 0;
    if (ob == 0 && oc == -1) return 1;
    if (ob == 0 && oc == 0) return 2;
    return 3;
}

bool corner_positive(const CellTopology& t, int corner) {
    return (t.sign_case >> corner) & 1;
}

bool is_simple(const CellTopology& t, const CellComponent& c,
               bool embedded) {
    if (c.loop_count != 1) return false;
    if (embedded) return true;
    const CellLoop& loop = t.loops[std::size_t(c.loops[0])];
    std::uint8_t seen = 0;
    for (int i = 0; i < loop.edge_count; ++i) {
        const std::uint8_t bit = std::uint8_t(1u << loop.faces[std::size_t(i)]);
        if (seen & bit) return false;
        seen |= bit;
    }
    return true;
}

// A loop's attachment vertices in the order that inner faces traverse them
// (opposite to the fill polygons across the cell's faces).
struct InnerCycle {
    std::uint8_t count = 0;
    std::array<std::int8_t, 12> vertex{};
};

InnerCycle inner_cycle(const CellTopology& t, const CellLoop& loop,
                       const CellVertexPlan& plan, bool& consistent,
                       bool embedded) {
    int forward = 0;
    for (int i = 0; i < loop.edge_count; ++i) {
        const int e = loop.edges[std::size_t(i)];
        forward += cell_precedes_neighbour(
            e, loop.faces[std::size_t(i)],
            corner_positive(t, cube::kEdgeCorners[std::size_t(e)][0]));
    }
    consistent = forward == 0 || forward == loop.edge_count;
    // Fill polygons run a(e_i) → a(e_i+1) when C precedes its neighbour, so
    // the inner faces then need the reverse order.
    const bool reverse = 2 * forward > loop.edge_count;
    InnerCycle cycle;
    cycle.count = loop.edge_count;
    for (int i = 0; i < loop.edge_count; ++i) {
        const int src = reverse ? (loop.edge_count - i) % loop.edge_count : i;
        const int e = loop.edges[std::size_t(src)];
        cycle.vertex[std::size_t(i)] =
            embedded ? std::int8_t(kEdgePoint + e)
                     : plan.edge_vertex[std::size_t(e)];
    }
    return cycle;
}

void add_triangle(CellVertexPlan& plan, int a, int b, int c) {
    plan.triangles[plan.triangle_count++] = {std::int8_t(a), std::int8_t(b),
                                             std::int8_t(c)};
}

}  // namespace

bool cell_precedes_neighbour(int edge, int face, bool low_end_positive) {
    const int a = cube::kEdgeAxis[std::size_t(edge)];
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    const auto& low = cube::kCornerOffset[std::size_t(
        cube::kEdgeCorners[std::size_t(edge)][0])];
    const int ob = low[std::size_t(b)] ? -1 : 0;
    const int oc = low[std::size_t(c)] ? -1 : 0;
    // The neighbour across a face containing the edge differs in exactly the
    // face's axis, which is b or c.
    const bool across_b = face / 2 == b;
    const int nb = across_b ? -1 - ob : ob;
    const int nc = across_b ? oc : -1 - oc;
    const int rc = ring_index(ob, oc), rn = ring_index(nb, nc);
    return low_end_positive ? rn == (rc + 1) % 4 : rn == (rc + 3) % 4;
}

CellVertexPlan plan_cell_vertices(const CellTopology& t, bool embedded) {
    CellVertexPlan plan;
    plan.edge_vertex.fill(-1);
    auto add = [&](CellVertexRole role, int component, int edge) {
        plan.vertices[plan.vertex_count] = {role, std::int8_t(component),
                                            std::int8_t(edge)};
        return plan.vertex_count++;
    };
    for (int ci = 0; ci < t.component_count; ++ci) {
        const CellComponent& c = t.components[std::size_t(ci)];
        if (is_simple(t, c, embedded)) {
            const int v = add(CellVertexRole::Component, ci, -1);
            for (int e = 0; e < 12; ++e)
                if ((c.edge_mask >> e) & 1)
                    plan.edge_vertex[std::size_t(e)] = std::int8_t(v);
            continue;
        }
        ++plan.split_components;
        if (embedded) {
            add(CellVertexRole::Front, ci, -1);
            add(CellVertexRole::Back, ci, -1);
            for (int e = 0; e < 12; ++e)
                if ((c.edge_mask >> e) & 1)
                    plan.edge_vertex[std::size_t(e)] = std::int8_t(kTubeEdge);
            continue;
        }
        if (c.loop_count == 1) {
            add(CellVertexRole::Component, ci, -1);
        } else {
            add(CellVertexRole::Front, ci, -1);
            add(CellVertexRole::Back, ci, -1);
        }
        for (int e = 0; e < 12; ++e)
            if ((c.edge_mask >> e) & 1)
                plan.edge_vertex[std::size_t(e)] =
                    std::int8_t(add(CellVertexRole::Attachment, ci, e));
    }
    return plan;
}

int inner_triangle_count(const CellTopology& t, bool embedded) {
    int n = 0;
    for (int ci = 0; ci < t.component_count; ++ci) {
        const CellComponent& c = t.components[std::size_t(ci)];
        if (is_simple(t, c, embedded)) continue;
        for (int l = 0; l < c.loop_count; ++l) {
            const int k = t.loops[std::size_t(c.loops[std::size_t(l)])].edge_count;
            // A fan over one loop has k triangles; in a pillow each loop
            // adds k + 2 polygon corners (its arcs share two end vertices).
            n += c.loop_count == 1 ? k : k + 2;
        }
    }
    return n;
}

void build_inner_faces(
    const CellTopology& t,
    const std::array<Eigen::Vector3d, kMaxCellVertices>& position_local,
    CellVertexPlan& plan, const std::array<Eigen::Vector3d, 12>* edge_points) {
    plan.triangle_count = 0;
    const bool embedded = edge_points != nullptr;
    // Position of a cycle vertex: a cell vertex or an edge crossing.
    const auto at = [&](int id) -> const Eigen::Vector3d& {
        return id >= kEdgePoint ? (*edge_points)[std::size_t(id - kEdgePoint)]
                                : position_local[std::size_t(id)];
    };
    for (int ci = 0; ci < t.component_count; ++ci) {
        const CellComponent& c = t.components[std::size_t(ci)];
        if (is_simple(t, c, embedded)) continue;
        // The component's centre vertices come first among its vertices.
        int centre = -1, back = -1;
        for (int v = 0; v < plan.vertex_count; ++v) {
            const CellVertexSlot& s = plan.vertices[std::size_t(v)];
            if (s.component != ci) continue;
            if (s.role == CellVertexRole::Component ||
                s.role == CellVertexRole::Front)
                centre = v;
            if (s.role == CellVertexRole::Back) back = v;
        }
        std::array<InnerCycle, kMaxLoops> cycles{};
        for (int l = 0; l < c.loop_count; ++l) {
            bool consistent = true;
            cycles[std::size_t(l)] = inner_cycle(
                t, t.loops[std::size_t(c.loops[std::size_t(l)])], plan,
                consistent, embedded);
            plan.inconsistent_loops += !consistent;
        }
        if (c.loop_count == 1) {
            const InnerCycle& q = cycles[0];
            for (int i = 0; i < q.count; ++i)
                add_triangle(plan, q.vertex[std::size_t(i)],
                             q.vertex[std::size_t((i + 1) % q.count)], centre);
            continue;
        }
        // Pillow: cut each loop into a front arc around its attachment
        // nearest the front centre, and the complementary back arc.
        std::array<std::int8_t, 2 * (12 + 2 * kMaxLoops)> front{}, rear{};
        int nf = 0;
        std::array<std::array<std::int8_t, 14>, kMaxLoops> back_arcs{};
        std::array<int, kMaxLoops> back_len{};
        for (int l = 0; l < c.loop_count; ++l) {
            const InnerCycle& q = cycles[std::size_t(l)];
            const int k = q.count;
            int nearest = 0;
            double best = 1e300;
            for (int i = 0; i < k; ++i) {
                const double d = (at(q.vertex[std::size_t(i)]) -
                                  position_local[std::size_t(centre)])
                                     .squaredNorm();
                if (d < best) best = d, nearest = i;
            }
            int arc = std::max(1, k / 2);  // front arc length (edges)
            int i1 = (nearest - arc / 2 + k) % k;
            if (embedded && back >= 0) {
                // The front arc is the loop's run of crossings nearer the
                // front centre than the back one, when there is exactly one
                // such run (the pillow then parts the tube along its sides,
                // between the centres).
                const auto nearer_front = [&](int i) {
                    const Eigen::Vector3d& y = at(q.vertex[std::size_t(i % k)]);
                    return (y - position_local[std::size_t(centre)]).squaredNorm() <
                           (y - position_local[std::size_t(back)]).squaredNorm();
                };
                int runs = 0, start = -1, len = 0;
                for (int i = 0; i < k; ++i)
                    if (nearer_front(i) && !nearer_front(i + k - 1)) ++runs, start = i;
                if (runs == 1) {
                    while (len < k && nearer_front(start + len)) ++len;
                    // A run of r crossings spans r − 1 edges; a single one
                    // takes the edge after it.
                    arc = std::clamp(len - 1, 1, k - 1);
                    i1 = start;
                }
            }
            for (int s = 0; s <= arc; ++s)
                front[std::size_t(nf++)] = q.vertex[std::size_t((i1 + s) % k)];
            int& nb = back_len[std::size_t(l)];
            for (int s = arc; s <= k; ++s)
                back_arcs[std::size_t(l)][std::size_t(nb++)] =
                    q.vertex[std::size_t((i1 + s) % k)];
        }
        int nr = 0;
        for (int l = c.loop_count - 1; l >= 0; --l)
            for (int s = 0; s < back_len[std::size_t(l)]; ++s)
                rear[std::size_t(nr++)] = back_arcs[std::size_t(l)][std::size_t(s)];
        for (int i = 0; i < nf; ++i)
            add_triangle(plan, front[std::size_t(i)],
                         front[std::size_t((i + 1) % nf)], centre);
        for (int i = 0; i < nr; ++i)
            add_triangle(plan, rear[std::size_t(i)],
                         rear[std::size_t((i + 1) % nr)], back);
    }
}

}  // namespace isoray
