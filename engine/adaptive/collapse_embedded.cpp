#include "engine/adaptive/collapse_embedded.h"

#include <algorithm>
#include <array>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/detail/union_find.h"
#include "octree/cell_key.h"

namespace isoray {
namespace {

// Label of a position outside the cell grid (the volume's box beyond).
constexpr std::uint32_t kOutside = 0xfffffffeu;
// Fine vertices handed to one task: up to four leaf searches per crossing.
constexpr std::size_t kVertexGrain = 4096;

enum class Kind : std::uint8_t {
    Cell,       // a cell's vertex
    Kept,       // a crossing on a minimal edge, or of a finest leaf
    Interior,   // a crossing inside a leaf
    FacePoint,  // a crossing inside a face piece
};

struct Edge {
    long p[3];  // grid point the edge starts at
    int axis;
};

class Collapser {
public:
    Collapser(const octree::Octree& tree, std::span<const std::int64_t> cell,
              std::span<const std::int64_t> edge,
              std::span<const std::uint32_t> leaf_vertex)
        : tree_(tree), cell_(cell), edge_(edge), leaf_vertex_(leaf_vertex) {
        const auto& d = tree.box().dims_finest;
        n_[0] = long(d[0]);
        n_[1] = long(d[1]);
        n_[2] = long(d[2]);
        // Small boxes (a region's brick copy): every cell's leaf in a
        // dense array, filled leaf by leaf (the leaves tile the box), as
        // the rings ask for most cells near the surface several times.
        if (n_[0] * n_[1] * n_[2] <= kDenseCells) {
            dense_.assign(std::size_t(n_[0] * n_[1] * n_[2]), kOutside);
            const int depth = tree.depth();
            for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
                const octree::IndexXyz m = octree::min_corner_finest(tree.leaves()[l], depth);
                const long s = long(octree::size_finest(tree.leaves()[l], depth));
                const long z1 = std::min(long(m[2]) + s, n_[2]);
                const long y1 = std::min(long(m[1]) + s, n_[1]);
                const long x1 = std::min(long(m[0]) + s, n_[0]);
                for (long z = long(m[2]); z < z1; ++z)
                    for (long y = long(m[1]); y < y1; ++y)
                        for (long x = long(m[0]); x < x1; ++x)
                            dense_[std::size_t(x + n_[0] * (y + n_[1] * z))] = std::uint32_t(l);
            }
        }
    }

    // The leaf of cell (x, y, z), or kOutside.
    std::uint32_t label(long x, long y, long z) const {
        if (x < 0 || y < 0 || z < 0 || x >= n_[0] || y >= n_[1] || z >= n_[2])
            return kOutside;
        if (!dense_.empty()) return dense_[std::size_t(x + n_[0] * (y + n_[1] * z))];
        const auto l = tree_.find_leaf({std::uint32_t(x), std::uint32_t(y),
                                        std::uint32_t(z)});
        return l ? std::uint32_t(l->index) : kOutside;
    }
    // FineMesh::vertex_cell of cell p, or −2 outside the grid.
    std::int64_t cell_id(const long* p) const {
        for (int a = 0; a < 3; ++a)
            if (p[a] < 0 || p[a] >= n_[a]) return -2;
        return p[0] + n_[0] * (p[1] + n_[1] * p[2]);
    }
    std::array<long, 3> cell_of(std::uint32_t v) const {
        const std::int64_t id = cell_[v];
        return {long(id % n_[0]), long(id / n_[0] % n_[1]),
                long(id / (n_[0] * n_[1]))};
    }
    Edge edge_of(std::uint32_t v) const {
        const std::int64_t id = edge_[v];
        const std::int64_t lin = id / 3;
        const std::int64_t sx = n_[0] + 1, sy = n_[1] + 1;
        return {{long(lin % sx), long(lin / sx % sy), long(lin / (sx * sy))},
                int(id % 3)};
    }
    bool is_crossing(std::uint32_t v) const { return edge_[v] >= 0; }
    bool is_coarse(std::uint32_t leaf) const {
        return leaf < leaf_vertex_.size() && leaf_vertex_[leaf] != kNoCollapseLeaf;
    }
    std::uint32_t vertex_of(std::uint32_t leaf) const {
        return leaf_vertex_[leaf];
    }

    // The four cells around edge e, (b−1, c−1), (b, c−1), (b−1, c), (b, c)
    // on its two other axes b < c.
    // `last`: r[3] (the cell at e.p) if known, else kNoCollapseLeaf.
    std::array<std::uint32_t, 4> ring(const Edge& e, std::uint32_t last) const {
        const int b = e.axis == 0 ? 1 : 0, c = e.axis == 2 ? 1 : 2;
        std::array<std::uint32_t, 4> out{};
        out[3] = last;
        for (int q = 0; q < (last == kNoCollapseLeaf ? 4 : 3); ++q) {
            long x[3] = {e.p[0], e.p[1], e.p[2]};
            x[b] -= (q & 1) ? 0 : 1;
            x[c] -= (q & 2) ? 0 : 1;
            out[std::size_t(q)] = label(x[0], x[1], x[2]);
        }
        return out;
    }

    // The two cells on either side of the grid face that holds both edges
    // (of two of its sides), or nullopt if no face does.
    std::optional<std::pair<std::array<long, 3>, int>> common_face(
        const Edge& e, const Edge& f) const {
        // The face: normal axis n, at coordinate w, its cell-space corner.
        int n = -1;
        if (e.axis == f.axis) {
            const int a = e.axis;
            if (e.p[a] != f.p[a]) return std::nullopt;
            int moved = -1, count = 0;
            for (int d = 0; d < 3; ++d) {
                if (d == a || e.p[d] == f.p[d]) continue;
                if (std::abs(e.p[d] - f.p[d]) != 1) return std::nullopt;
                moved = d;
                ++count;
            }
            if (count != 1) return std::nullopt;
            n = 3 - a - moved;
        } else {
            n = 3 - e.axis - f.axis;
            if (e.p[n] != f.p[n]) return std::nullopt;
            // e runs along e.axis from e.p: f must start on it or at its end,
            // and e likewise on f.
            const int a = e.axis, b = f.axis;
            if (f.p[a] != e.p[a] && f.p[a] != e.p[a] + 1) return std::nullopt;
            if (e.p[b] != f.p[b] && e.p[b] != f.p[b] + 1) return std::nullopt;
        }
        // The face's low corner: the componentwise minimum of both edges'.
        std::array<long, 3> lo{};
        for (int d = 0; d < 3; ++d) lo[std::size_t(d)] = std::min(e.p[d], f.p[d]);
        return std::make_pair(lo, n);
    }

private:
    const octree::Octree& tree_;
    std::span<const std::int64_t> cell_, edge_;
    std::span<const std::uint32_t> leaf_vertex_;
    // Cells up to which the dense leaf array is built (4 bytes each).
    static constexpr long kDenseCells = long(1) << 21;
    std::vector<std::uint32_t> dense_;
    long n_[3] = {0, 0, 0};
};

}  // namespace

CollapseEmbeddedResult collapse_embedded(
    const octree::Octree& tree, const IndexedMesh& fine,
    std::span<const std::int64_t> vertex_cell,
    std::span<const std::int64_t> vertex_edge,
    std::span<const std::uint8_t> coarse,
    const CollapseEmbeddedParams& params) {
    const std::size_t nv = fine.points_world.size();
    if (vertex_cell.size() != nv || vertex_edge.size() != nv ||
        coarse.size() != tree.leaf_count())
        throw std::invalid_argument(
            "collapse_embedded: vertex cells, vertex edges or leaf marks do "
            "not match the mesh and tree");
    CollapseEmbeddedResult out;
    out.leaf_vertex.assign(tree.leaf_count(), kNoCollapseLeaf);
    // Leaf of every cell vertex, then each coarse leaf's smallest (filling
    // leaf_vertex, which `co` reads in place).
    const Collapser co(tree, vertex_cell, vertex_edge, out.leaf_vertex);
    out.leaf_of.assign(nv, kNoCollapseLeaf);
    parallel_for(params.policy, nv, kVertexGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            if (vertex_edge[i] >= 0 || vertex_cell[i] < 0) continue;
            const auto c = co.cell_of(std::uint32_t(i));
            out.leaf_of[i] = co.label(c[0], c[1], c[2]);
        }
    });
    for (std::size_t i = 0; i < nv; ++i) {
        const std::uint32_t l = out.leaf_of[i];
        if (l < coarse.size() && coarse[l] && out.leaf_vertex[l] == kNoCollapseLeaf)
            out.leaf_vertex[l] = std::uint32_t(i);
    }
    const int depth = tree.depth();
    out.rep.resize(nv);
    std::vector<Kind> kind(nv, Kind::Kept);
    // Per face point: one of its piece's two leaves (to split if its path
    // has no end); per vertex marks of leaves found broken.
    std::vector<std::uint32_t> piece_leaf(nv, kNoCollapseLeaf);
    std::vector<std::uint8_t> broken(tree.leaf_count(), 0);

    // 1. Each vertex: a cell's joins its leaf's vertex; a crossing by the
    //    leaves around its edge.
    parallel_for(params.policy, nv, kVertexGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const auto v = std::uint32_t(i);
            out.rep[i] = v;
            if (!co.is_crossing(v)) {
                kind[i] = Kind::Cell;
                const std::uint32_t l = out.leaf_of[i];
                if (co.is_coarse(l)) out.rep[i] = co.vertex_of(l);
                continue;
            }
            // The cell at the edge's low end owns the crossing and numbers
            // it right after its own vertices (at most three crossings
            // each): found there, its leaf is r[3] without a search, and
            // a finest leaf's edge is a minimal edge, kept.
            const Edge edge = co.edge_of(v);
            std::uint32_t owner = kNoCollapseLeaf;
            const std::int64_t owner_cell = co.cell_id(edge.p);
            for (std::size_t u = i; u-- > 0 && u + 4 > i;)
                if (!co.is_crossing(std::uint32_t(u))) {
                    if (vertex_cell[u] == owner_cell) owner = out.leaf_of[u];
                    break;
                }
            if (owner != kNoCollapseLeaf && tree.leaves()[owner].level == depth)
                continue;
            const auto r = co.ring(edge, owner);
            if (r[0] == r[1] && r[1] == r[2] && r[2] == r[3]) {
                if (co.is_coarse(r[0])) {
                    kind[i] = Kind::Interior;
                    out.rep[i] = co.vertex_of(r[0]);
                }
                continue;
            }
            const bool split_c = r[0] == r[1] && r[2] == r[3];  // plane across c
            const bool split_b = r[0] == r[2] && r[1] == r[3];
            if (split_c || split_b) {
                kind[i] = Kind::FacePoint;
                piece_leaf[i] = co.is_coarse(r[0]) ? r[0] : r[3];
            }
        }
    });
    out.stats.face_points =
        std::size_t(std::count(kind.begin(), kind.end(), Kind::FacePoint));

    // Each fine triangle with one cell vertex X and a chord p–q on a grid
    // face: the leaves on the face's two sides (X's first). Other triangles
    // (a tube's pillow) pass through.
    struct Cone {
        std::uint32_t x = 0, p = 0, q = 0, lx = 0, ly = 0;
        bool is_cone = false;
    };
    const auto cone_of = [&](const std::array<std::uint32_t, 3>& t) {
        Cone c;
        int cells = 0, at = 0;
        for (int k = 0; k < 3; ++k)
            if (!co.is_crossing(t[std::size_t(k)])) {
                ++cells;
                at = k;
            }
        if (cells != 1 || vertex_cell[t[std::size_t(at)]] < 0) return c;
        c.x = t[std::size_t(at)];
        c.p = t[std::size_t((at + 1) % 3)];
        c.q = t[std::size_t((at + 2) % 3)];
        const auto face = co.common_face(co.edge_of(c.p), co.edge_of(c.q));
        if (!face) return c;
        // The cell across the face from X's.
        const auto cell = co.cell_of(c.x);
        const auto& [lo, n] = *face;
        std::array<long, 3> other = cell;
        const auto un = std::size_t(n);
        if (lo[un] == cell[un]) other[un] -= 1;
        else if (lo[un] == cell[un] + 1) other[un] += 1;
        else return c;
        c.lx = out.leaf_of[c.x];
        c.ly = co.label(other[0], other[1], other[2]);
        c.is_cone = true;
        return c;
    };
    const std::size_t nt = fine.triangles.size();
    std::vector<Cone> cones(nt);
    parallel_for(params.policy, nt, kVertexGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) cones[i] = cone_of(fine.triangles[i]);
    });
    const auto is_diamond = [&](const std::array<std::uint32_t, 4>& q) {
        return !co.is_crossing(q[0]) && co.is_crossing(q[1]) &&
               !co.is_crossing(q[2]) && co.is_crossing(q[3]);
    };

    // 2. Face points: the chords between them on faces between leaves join
    //    their path across the piece; each path takes its smaller-numbered
    //    end on the piece's border. (Chords on faces inside a leaf would
    //    join paths of two pieces that meet at the leaf's edge.)
    detail::UnionFind sets(nv);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> ends;  // point, end
    const auto chord = [&](std::uint32_t p, std::uint32_t q) {
        const bool fp = kind[p] == Kind::FacePoint, fq = kind[q] == Kind::FacePoint;
        if (fp && fq) sets.unite(p, q);
        else if (fp && kind[q] == Kind::Kept) ends.emplace_back(p, q);
        else if (fq && kind[p] == Kind::Kept) ends.emplace_back(q, p);
    };
    for (const Cone& c : cones)
        if (c.is_cone && c.lx != c.ly) chord(c.p, c.q);
    for (const auto& q : fine.quads)
        if (is_diamond(q) && out.leaf_of[q[0]] != out.leaf_of[q[2]]) chord(q[1], q[3]);
    std::vector<std::uint32_t> end_of(nv, kNoCollapseLeaf);
    for (const auto& [p, q] : ends) {
        std::uint32_t& e = end_of[sets.find(p)];
        e = std::min(e, q);
    }
    for (std::size_t i = 0; i < nv; ++i) {
        if (kind[i] != Kind::FacePoint) continue;
        const std::uint32_t e = end_of[sets.find(std::uint32_t(i))];
        if (e == kNoCollapseLeaf) {
            // A path with no end (a loop inside the piece): split.
            if (piece_leaf[i] < broken.size()) broken[piece_leaf[i]] = 1;
            continue;
        }
        out.rep[i] = e;
    }

    // 3. Faces, count → prefix sum → fill over chunks of fine faces (its
    //    triangles, then its quads), so the output keeps the fine order.
    //    `visit` gives fine face f's output triangles, quads and rim sides
    //    (leaf, from, to) of coarse leaves' cones, in order.
    const auto& rep = out.rep;
    struct Counts {
        std::size_t tris = 0, quads = 0, rims = 0, collapsed = 0, splits = 0;
        bool passed = false;  // a face passed through: see below
    };
    const auto visit = [&](std::size_t f, Counts& k, auto&& tri, auto&& quad,
                           auto&& rim_side) {
        // Cone triangle (X', p', q') of fine cell vertex x in leaf lx,
        // written starting at `first` (0: X, 1: p, 2: q) as the fine
        // triangle was.
        const auto cone = [&](std::uint32_t x, std::uint32_t p, std::uint32_t q,
                              std::uint32_t lx, int first) {
            const std::uint32_t a = rep[x], b = rep[p], c = rep[q];
            if (b == c || a == b || a == c) {
                ++k.collapsed;
                return;
            }
            const std::array<std::uint32_t, 3> t{a, b, c};
            tri(std::array<std::uint32_t, 3>{t[std::size_t(first)],
                                             t[std::size_t((first + 1) % 3)],
                                             t[std::size_t((first + 2) % 3)]});
            if (co.is_coarse(lx)) rim_side(std::array<std::uint32_t, 3>{lx, b, c});
        };
        if (f < nt) {
            const Cone& c = cones[f];
            const auto& t = fine.triangles[f];
            if (!c.is_cone) {
                k.passed = true;
                tri(std::array<std::uint32_t, 3>{rep[t[0]], rep[t[1]], rep[t[2]]});
            } else if (c.lx == c.ly) {
                ++k.collapsed;
            } else {
                cone(c.x, c.p, c.q, c.lx, t[0] == c.x ? 0 : t[0] == c.p ? 1 : 2);
            }
            return;
        }
        const auto& q = fine.quads[f - nt];
        if (!is_diamond(q)) {
            k.passed = true;
            quad(std::array<std::uint32_t, 4>{rep[q[0]], rep[q[1]], rep[q[2]], rep[q[3]]});
            return;
        }
        const std::uint32_t lx = out.leaf_of[q[0]], ly = out.leaf_of[q[2]];
        if (lx == ly) {
            ++k.collapsed;
        } else if (!co.is_coarse(lx) && !co.is_coarse(ly)) {
            quad(q);
        } else {
            // (X, p1, Y, p0) along its chord: (X, p1, p0) and (Y, p0, p1).
            ++k.splits;
            cone(q[0], q[1], q[3], lx, 0);
            cone(q[2], q[3], q[1], ly, 0);
        }
    };
    constexpr std::size_t kFaceGrain = 4096;
    const std::size_t nf = nt + fine.quads.size();
    const std::size_t chunks = (nf + kFaceGrain - 1) / kFaceGrain;
    std::vector<Counts> at(chunks + 1);
    parallel_for(params.policy, chunks, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            Counts k;
            for (std::size_t f = c * kFaceGrain; f < std::min(nf, (c + 1) * kFaceGrain); ++f)
                visit(f, k, [&](const auto&) { ++k.tris; },
                      [&](const auto&) { ++k.quads; },
                      [&](const auto&) { ++k.rims; });
            at[c + 1] = k;
        }
    });
    for (std::size_t c = 0; c < chunks; ++c) {  // exclusive prefix sums
        Counts& n = at[c + 1];
        n.passed = n.passed || at[c].passed;  // any chunk so far
        n.tris += at[c].tris;
        n.quads += at[c].quads;
        n.rims += at[c].rims;
        n.collapsed += at[c].collapsed;
        n.splits += at[c].splits;
    }
    out.triangles.resize(at[chunks].tris);
    out.quads.resize(at[chunks].quads);
    auto& rim = out.rim;
    rim.resize(at[chunks].rims);
    out.stats.collapsed_faces = at[chunks].collapsed;
    out.stats.chord_splits = at[chunks].splits;
    parallel_for(params.policy, chunks, 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            Counts k;
            std::size_t t = at[c].tris, u = at[c].quads, r = at[c].rims;
            for (std::size_t f = c * kFaceGrain; f < std::min(nf, (c + 1) * kFaceGrain); ++f)
                visit(f, k, [&](const auto& x) { out.triangles[t++] = x; },
                      [&](const auto& x) { out.quads[u++] = x; },
                      [&](const auto& x) { rim[r++] = x; });
        }
    });
    // A face that passed through (a tube's pillow, in its finest cell) must
    // not touch a coarse leaf: its leaves are split if it does.
    if (at[chunks].passed) {
        const auto mark = [&](const std::uint32_t* v, int n) {
            for (int i = 0; i < n; ++i) {
                const std::uint32_t l = out.leaf_of[v[i]];
                if (l != kNoCollapseLeaf && co.is_coarse(l)) broken[l] = 1;
            }
        };
        for (std::size_t f = 0; f < nt; ++f)
            if (!cones[f].is_cone) mark(fine.triangles[f].data(), 3);
        for (const auto& q : fine.quads)
            if (!is_diamond(q)) mark(q.data(), 4);
    }

    // 4. Each coarse leaf's rim is one cycle: every crossing once as a
    //    side's start and once as an end, and one walk covers them.
    std::sort(rim.begin(), rim.end());
    for (std::size_t b = 0; b < rim.size();) {
        std::size_t e = b;
        while (e < rim.size() && rim[e][0] == rim[b][0]) ++e;
        bool ok = true;
        for (std::size_t i = b + 1; i < e; ++i)
            if (rim[i][1] == rim[i - 1][1]) ok = false;  // a start twice
        std::vector<std::uint32_t> to;
        for (std::size_t i = b; i < e; ++i) to.push_back(rim[i][2]);
        std::sort(to.begin(), to.end());
        for (std::size_t i = b; ok && i < e; ++i)
            if (to[i - b] != rim[i][1]) ok = false;  // starts ≠ ends
        if (ok) {
            std::size_t steps = 0;
            std::uint32_t at = rim[b][1];
            do {
                const auto it = std::lower_bound(
                    rim.begin() + std::ptrdiff_t(b), rim.begin() + std::ptrdiff_t(e),
                    std::array<std::uint32_t, 3>{rim[b][0], at, 0});
                at = (*it)[2];
                ++steps;
            } while (at != rim[b][1] && steps <= e - b);
            ok = steps == e - b;
        }
        if (!ok || e - b < 3) broken[rim[b][0]] = 1;
        b = e;
    }
    // A coarse leaf without a rim lost its surface.
    {
        std::vector<std::uint8_t> has_rim(tree.leaf_count(), 0);
        for (const auto& r : rim) has_rim[r[0]] = 1;
        for (std::size_t l = 0; l < has_rim.size(); ++l)
            if (out.leaf_vertex[l] != kNoCollapseLeaf && !has_rim[l]) broken[l] = 1;
    }
    for (std::size_t l = 0; l < broken.size(); ++l)
        if (broken[l]) out.bad_leaves.push_back(std::uint32_t(l));
    out.stats.broken_leaves = out.bad_leaves.size();
    return out;
}

}  // namespace isoray
