// Step 6 of dual_contour.h: the embedded mesh's diamonds split, quads to triangles, coincident
// vertices welded, the statistics.

#include "engine/uniform/detail/mesher.h"

#include "engine/detail/union_find.h"
#include "engine/mesh/compact_vertices.h"

namespace isoray::detail {

// Embedded meshes: each diamond quad (X, p1, Y, p0) of the fill splits
// along its dual edge X–Y only where that edge crosses the diamond's
// face at least tie_depth_ (cell units) inside it, as the coordinates
// will be written (float32), and its triangles have the larger smallest
// angle; else along its chord p1–p0, which lies on the face (both are
// embedded: docs/self-intersections.md). In quad mode a quad whose dual
// edge qualifies stays a quad: either split of it is embedded.
void Mesher::split_diamonds(IndexedMesh& mesh, DualContourStats& st) {
    const auto& P = mesh.points_world;
    const Eigen::Vector3d origin = view_.geometry.origin_world;
    const Eigen::Vector3d spacing = view_.geometry.spacing_world;
    const auto grid = [&](std::uint32_t v) {
        return Eigen::Vector3d(
            (detail::rounded_to_float32(P[v]) - origin).cwiseQuotient(spacing));
    };
    enum : std::uint8_t { kChord, kDual, kKeep };
    const std::size_t n = mesh.quads.size();
    std::vector<std::uint8_t> split(n);
    // Diamonds handed to one task: two roundings, a crossing and the
    // angles of four triangles each.
    constexpr std::size_t kGrain = 4096;
    parallel_for(params_.policy, n, kGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t q = b; q < e; ++q) {
            const auto& v = mesh.quads[q];
            const Diamond& d = diamonds_[q];
            bool dual = false;
            if (!d.chord_only) {
                const Eigen::Vector3d x = grid(v[0]), y = grid(v[2]);
                const int a = d.axis, u = (a + 1) % 3, w = (a + 2) % 3;
                const long cell[3] = {d.i + offset_.x(), d.j + offset_.y(),
                                      d.k + offset_.z()};
                const double plane = double(cell[a] + 1);
                const double t = (plane - x[a]) / (y[a] - x[a]);
                const Eigen::Vector3d p = x + t * (y - x);
                const double m = tie_depth_;
                dual = t > 0 && t < 1 && p[u] > double(cell[u]) + m &&
                       p[u] < double(cell[u] + 1) - m &&
                       p[w] > double(cell[w]) + m &&
                       p[w] < double(cell[w] + 1) - m;
            }
            split[q] = !dual ? kChord
                       : params_.faces == FaceKind::Quads ? kKeep
                       : splits_along_ac(P[v[0]], P[v[1]], P[v[2]], P[v[3]])
                           ? kDual
                           : kChord;
        }
    });
    const auto write = [&](std::size_t q, std::array<std::uint32_t, 3>* t) {
        const auto& v = mesh.quads[q];
        if (split[q] == kDual) {
            t[0] = {v[0], v[1], v[2]};
            t[1] = {v[0], v[2], v[3]};
        } else {
            t[0] = {v[1], v[2], v[3]};
            t[1] = {v[3], v[0], v[1]};
        }
    };
    const std::size_t first = mesh.triangles.size();
    if (params_.faces == FaceKind::Triangles) {
        mesh.triangles.resize(first + 2 * n);
        parallel_for(params_.policy, n, kGrain, [&](std::size_t b, std::size_t e) {
            for (std::size_t q = b; q < e; ++q)
                write(q, &mesh.triangles[first + 2 * q]);
        });
        mesh.quads.clear();
    } else {
        std::size_t kept = 0;  // quads stay in place, compacted
        for (std::size_t q = 0; q < n; ++q) {
            if (split[q] == kKeep) {
                mesh.quads[kept++] = mesh.quads[q];
                continue;
            }
            mesh.triangles.resize(mesh.triangles.size() + 2);
            write(q, &mesh.triangles[mesh.triangles.size() - 2]);
        }
        mesh.quads.resize(kept);
    }
    st.chord_diamonds = std::size_t(std::count(split.begin(), split.end(), kChord));
    diamonds_ = {};
}

// Tie clean-up, welding, the quad split and the stats.
void Mesher::finish(FineMesh& out, const Stats& s) {
    IndexedMesh& mesh = out.mesh;
    auto& st = out.stats;
    st.zero_volume_components = count_tie_only_components(mesh);
    if (params_.embedded) split_diamonds(mesh, st);
    st.welded_vertices = weld_coincident(mesh, st.dropped_faces);
    if (params_.faces == FaceKind::Triangles && !params_.embedded) {
        auto quads = std::exchange(mesh.quads, {});
        append_split_quads(mesh.points_world, quads, mesh.triangles,
                           params_.policy);
        put_back(quads, slot(&Buffers::quads));
    }
    out.vertex_cell = std::move(vertex_cell_);
    out.vertex_edge = std::move(vertex_edge_);
    st.inner_triangles = s.inner_triangles;
    st.fill_polygons = s.fill_polygons;
    st.attachment_fallbacks = s.attachment_fallbacks;
    st.placement_fallbacks = s.placement_fallbacks;
    st.inconsistent_loops = s.inconsistent_loops;
    st.tie_vertices = s.tie_vertices;
    st.shallow_tie_vertices = s.shallow_tie_vertices;
    st.edge_points = s.edge_points;
    st.tangled_pillows = s.tangled_pillows;
    st.tangled_pillows_left = s.tangled_pillows_left;
    st.cone_refits = s.cone_refits;
    st.vertices = mesh.points_world.size();
    st.boundary_vertices = boundary_keys_.size();
    st.triangles = mesh.triangles.size();
    st.quads = mesh.quads.size();
}

// Keeps the vertices referenced by `tris`/`quads`, in order, and remaps.
void Mesher::compact(IndexedMesh& mesh,
                     std::vector<std::array<std::uint32_t, 3>>& tris,
                     std::vector<std::array<std::uint32_t, 4>>& quads,
                     std::vector<std::uint8_t>* flags) {
    const auto& P = mesh.points_world;
    const std::vector<std::uint32_t> kept = compact_vertices(P.size(), tris, quads);
    std::vector<Eigen::Vector3d> points;
    std::vector<std::uint8_t> kept_flags;
    std::vector<std::int64_t> kept_cells, kept_edges;
    points.reserve(kept.size());
    for (const std::uint32_t i : kept) {
        points.push_back(P[i]);
        if (flags) kept_flags.push_back((*flags)[i]);
        if (!vertex_cell_.empty()) kept_cells.push_back(vertex_cell_[i]);
        if (!vertex_edge_.empty()) kept_edges.push_back(vertex_edge_[i]);
    }
    if (!vertex_cell_.empty()) vertex_cell_ = std::move(kept_cells);
    if (!vertex_edge_.empty()) vertex_edge_ = std::move(kept_edges);
    mesh.points_world = std::move(points);
    mesh.triangles = std::move(tris);
    mesh.quads = std::move(quads);
    if (flags) *flags = std::move(kept_flags);
}

// A connected piece of the mesh all of whose vertices sit on the
// tie-perturbed surface has a positive side made only of samples equal
// to iso (e.g. one sample at iso among lower ones). Under the tie
// convention iso − 0⁺ it is a real closed piece of the perturbed surface
// {f = iso − ε}, a small sphere around those samples, and is kept; it
// is only counted.
std::size_t Mesher::count_tie_only_components(const IndexedMesh& mesh) {
    if (std::find(suspect_.begin(), suspect_.end(), kTieVertex) ==
        suspect_.end())
        return 0;
    const std::size_t n = mesh.points_world.size();
    UnionFind sets(n);
    for (const auto& t : mesh.triangles) sets.unite(t[0], t[1]), sets.unite(t[1], t[2]);
    for (const auto& q : mesh.quads)
        sets.unite(q[0], q[1]), sets.unite(q[1], q[2]), sets.unite(q[2], q[3]);
    std::vector<std::uint8_t> has_exact(n, 0);
    for (std::size_t i = 0; i < n; ++i)
        if (suspect_[i] != kTieVertex) has_exact[sets.find(std::uint32_t(i))] = 1;
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i)
        count += sets.find(std::uint32_t(i)) == i && !has_exact[i] &&
                 suspect_[i] == kTieVertex;
    return count;
}

// Ties (samples equal to iso) and near-ties can leave a component whose
// surface inside a cell has no interior point: the set {f = iso} there
// is a corner, an edge or a face of the cell (or lies within rounding of
// one), and every cell around it puts its vertex on that same spot.
// Such vertices are welded into one and the faces they collapse are
// dropped, as collapsing a zero-area patch to a point; an isolated
// sample at iso among lower ones, the point-sized set {f = iso}, thus
// disappears. Only vertices flagged as suspect (closer than kWeldDepth
// to their cell's boundary, tie vertices, box crossings at a sample) are
// compared.
std::size_t Mesher::weld_coincident(IndexedMesh& mesh, std::size_t& dropped) {
    dropped = 0;
    std::vector<std::uint32_t> cand;
    for (std::size_t i = 0; i < suspect_.size(); ++i)
        if (suspect_[i]) cand.push_back(std::uint32_t(i));
    if (cand.size() < 2) return 0;
    const auto& P = mesh.points_world;
    const auto less = [&](std::uint32_t a, std::uint32_t b) {
        const auto& p = P[a];
        const auto& q = P[b];
        if (p.x() != q.x()) return p.x() < q.x();
        if (p.y() != q.y()) return p.y() < q.y();
        if (p.z() != q.z()) return p.z() < q.z();
        return a < b;
    };
    std::sort(cand.begin(), cand.end(), less);
    // (vertex, the smallest index of its run of equal positions) for
    // every candidate but the first of its run; the full remap table is
    // built only if there is one (mostly there is none, and a fresh
    // table of every vertex costs its page faults).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> merged;
    for (std::size_t a = 0; a < cand.size();) {
        std::size_t b = a + 1;
        for (; b < cand.size() && P[cand[b]] == P[cand[a]]; ++b)
            merged.emplace_back(cand[b], cand[a]);
        a = b;
    }
    if (merged.empty()) return 0;
    std::vector<std::uint32_t> rep(P.size());
    for (std::size_t i = 0; i < rep.size(); ++i) rep[i] = std::uint32_t(i);
    for (const auto& [v, r] : merged) rep[v] = r;
    const std::size_t welded = merged.size();
    std::vector<std::array<std::uint32_t, 3>> tris;
    tris.reserve(mesh.triangles.size());
    for (auto t : mesh.triangles) {
        for (auto& x : t) x = rep[x];
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
            ++dropped;
            continue;
        }
        tris.push_back(t);
    }
    std::vector<std::array<std::uint32_t, 4>> quads;
    for (auto q : mesh.quads) {
        std::uint32_t v[4];
        int n = 0;
        for (int i = 0; i < 4; ++i) {
            const std::uint32_t x = rep[q[std::size_t(i)]];
            if (n == 0 || v[n - 1] != x) v[n++] = x;
        }
        if (n > 1 && v[n - 1] == v[0]) --n;
        if (n == 4) quads.push_back({v[0], v[1], v[2], v[3]});
        else if (n == 3) tris.push_back({v[0], v[1], v[2]});
        else ++dropped;
    }
    compact(mesh, tris, quads, nullptr);
    return welded;
}

}  // namespace isoray::detail
