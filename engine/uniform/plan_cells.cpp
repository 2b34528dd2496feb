// Step 3 of dual_contour.h: per active cell, its topology (classify_cell) and vertex plan
// (plan_cell_vertices), summarised in the cell's record for the face passes.

#include "engine/uniform/detail/mesher.h"

namespace isoray::detail {

// `kept`: the topology the plan pass found for this cell, if any (then
// it is not classified again).
void Mesher::classify(const ActiveCell& c, PlannedCell& w,
                      const CellTopology* kept) const {
    load(c.i, c.j, c.k, w.corners);
    w.values = relative_values(w.corners);
    if (kept)
        w.topo = *kept;
    else
        classify_cell(w.corners, w.topo);
    const SignOnlySummary& known = sign_determined_summaries()[w.topo.sign_case];
    w.plan = known.valid ? known.plan
                         : plan_cell_vertices(w.topo, params_.embedded);
}

// 3. Per active cell: classify and plan; keep what the face passes need
//    in the ActiveCell; count vertices → scan.
void Mesher::plan_cells(DualContourStats& stats) {
    chunks_.assign((cells_.size() + kCellGrain - 1) / kCellGrain, {});
    kept_topology_.resize(chunks_.size());
    const Stats s = parallel_reduce(
        params_.policy, cells_.size(), kCellGrain, Stats{},
        [&](std::size_t b, std::size_t e) {
            Stats st;
            PlannedCell w;
            std::size_t vertices = 0;
            bool several = false;
            const auto& sign_only = sign_determined_summaries();
            auto& kept = kept_topology_[b / kCellGrain];
            kept.clear();
            for (std::size_t q = b; q < e; ++q) {
                ActiveCell& c = cells_[q];
                const SignOnlySummary& known =
                    sign_only[sign_case_at(c.i, c.j, c.k)];
                if (known.valid) {
                    copy_summary(known.cell, c);
                } else {
                    classify(c, w);
                    st.tunnel_cells += w.topo.is_tunnel();
                    st.split_components += w.plan.split_components;
                    // Inner triangles are known from the topology alone.
                    w.plan.triangle_count = std::uint8_t(
                        inner_triangle_count(w.topo, params_.embedded));
                    summarize(w, c);
                    kept.push_back(w.topo);
                }
                vertices += c.vertex_count + owned_edge_point_count(c);
                // Cleared below for the low neighbours of cells with
                // several vertices. (An embedded mesh has a pair of
                // triangles on every face segment.)
                c.flags = c.vertex_count == 1 && !params_.embedded
                              ? kQuietHighFaces
                              : 0;
                several |= c.vertex_count > 1;
            }
            chunks_[b / kCellGrain].vertices = vertices;
            chunks_[b / kCellGrain].has_several_vertex_cells = several;
            return st;
        },
        [](Stats a, const Stats& b) { return a += b; });
    stats.tunnel_cells = s.tunnel_cells;
    stats.split_components = s.split_components;
    std::size_t v = 0;
    for (ChunkOffsets& chunk : chunks_) {
        chunk.first_vertex = v;
        v += chunk.vertices;
    }
    if (v > std::numeric_limits<std::uint32_t>::max())
        throw InvalidInput("dual_contour: more than 2^32 vertices");
    cell_vertices_ = v;
    for_each_chunk([&](ChunkOffsets& chunk, std::size_t c0, std::size_t c1) {
        std::size_t at = chunk.first_vertex;
        for (std::size_t q = c0; q < c1; ++q) {
            cells_[q].first_vertex = std::uint32_t(at);
            at += cells_[q].vertex_count + owned_edge_point_count(cells_[q]);
        }
    });
    // A cell with several vertices makes its low neighbours' shared
    // faces able to carry fill polygons (serial: such cells are rare,
    // and a neighbour's flag may be cleared from two chunks).
    Neighbours near(*this);
    for (std::size_t q = 0; q < chunks_.size(); ++q) {
        if (!chunks_[q].has_several_vertex_cells) continue;
        const std::size_t c1 = std::min((q + 1) * kCellGrain, cells_.size());
        for (std::size_t x = q * kCellGrain; x < c1; ++x) {
            const ActiveCell& c = cells_[x];
            if (c.vertex_count <= 1) continue;
            for (int axis = 0; axis < 3; ++axis) {
                const ActiveCell* low =
                    near.find(c, c.i - (axis == 0), c.j - (axis == 1),
                              c.k - (axis == 2));
                if (low)
                    cells_[std::size_t(low - cells_.data())].flags &=
                        std::uint8_t(~kQuietHighFaces);
            }
        }
    }
}

cube::SignCase Mesher::sign_case_at(long i, long j, long k) const {
    std::array<double, 8> value;
    sampler_.corners(i, j, k, value);
    unsigned sc = 0;
    for (int q = 0; q < 8; ++q) sc |= unsigned(positive(value[std::size_t(q)])) << q;
    return cube::SignCase(sc);
}

// The summary fields of an ActiveCell (all but coordinates and offsets).
void Mesher::copy_summary(const ActiveCell& from, ActiveCell& to) {
    to.edge_vertex_bits = from.edge_vertex_bits;
    to.vertex_count = from.vertex_count;
    to.inner_count = from.inner_count;
    to.sign_case = from.sign_case;
    to.segment_counts = from.segment_counts;
    to.segment_bits = from.segment_bits;
}

const std::array<Mesher::SignOnlySummary, 256>& Mesher::sign_determined_summaries() {
    static const std::array<SignOnlySummary, 256> table = [] {
        std::array<SignOnlySummary, 256> out{};
        for (int sc = 1; sc < 255; ++sc) {
            if (!sign_determines_topology(cube::SignCase(sc))) continue;
            PlannedCell w;
            for (int q = 0; q < 8; ++q)
                w.corners.value[std::size_t(q)] = ((sc >> q) & 1) ? 1 : -1;
            w.corners.isovalue = 0.0;
            w.topo = classify_cell(w.corners);
            w.plan = plan_cell_vertices(w.topo);
            out[std::size_t(sc)].plan = w.plan;
            w.plan.triangle_count =
                std::uint8_t(inner_triangle_count(w.topo));
            if (w.plan.vertex_count != 1 || w.plan.triangle_count != 0 ||
                w.topo.component_count != 1)
                throw std::logic_error(
                    "dual_contour: a sign-determined case is not a disk");
            summarize(w, out[std::size_t(sc)].cell);
            out[std::size_t(sc)].valid = true;
        }
        return out;
    }();
    return table;
}

void Mesher::summarize(const PlannedCell& w, ActiveCell& c) {
    c.vertex_count = w.plan.vertex_count;
    c.inner_count = w.plan.triangle_count;
    c.sign_case = w.topo.sign_case;
    c.edge_vertex_bits = 0;
    for (int e = 0; e < 12; ++e)
        if ((w.topo.cut_edges >> e) & 1)
            c.edge_vertex_bits |=
                std::uint64_t(w.plan.edge_vertex[std::size_t(e)])
                << (5 * e);
    c.segment_counts = 0;
    c.segment_bits = {};
    int n = 0;
    for (int f = 0; f < 6; ++f) {
        int on_face = 0;
        for (int l = 0; l < w.topo.loop_count; ++l) {
            const CellLoop& loop = w.topo.loops[std::size_t(l)];
            for (int s = 0; s < loop.edge_count; ++s) {
                if (loop.faces[std::size_t(s)] != f) continue;
                const int e0 = loop.edges[std::size_t(s)];
                const int e1 =
                    loop.edges[std::size_t((s + 1) % loop.edge_count)];
                const auto& fe = cube::kFaceEdges[std::size_t(f)];
                const auto at = [&](int e) {
                    return int(std::find(fe.begin(), fe.end(), e) -
                               fe.begin());
                };
                c.segment_bits[std::size_t(n / 2)] |= std::uint8_t(
                    (at(e0) | at(e1) << 2) << (4 * (n % 2)));
                ++n;
                ++on_face;
            }
        }
        c.segment_counts |= std::uint16_t(on_face << (2 * f));
    }
}

}  // namespace isoray::detail
