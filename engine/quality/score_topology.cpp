#include "engine/quality/detail/scoring.h"

namespace isoray::detail {


std::vector<EdgeRecord> collect_edges(const IndexedMesh& m) {
    // ((a, b), runs a → b with a < b) per face side, sorted: equal edges
    // become runs.
    std::vector<std::pair<std::uint64_t, bool>> keys;
    keys.reserve(3 * m.triangles.size() + 4 * m.quads.size());
    for_each_face(m, [&](std::uint32_t, std::span<const std::uint32_t> f) {
        for (std::size_t i = 0; i < f.size(); ++i) {
            const std::uint32_t u = f[i], v = f[(i + 1) % f.size()];
            const std::uint64_t lo = std::min(u, v), hi = std::max(u, v);
            keys.emplace_back(lo << 32 | hi, u < v);
        }
    });
    std::sort(keys.begin(), keys.end());
    std::vector<EdgeRecord> edges;
    for (std::size_t i = 0; i < keys.size();) {
        const std::uint64_t pair = keys[i].first;
        EdgeRecord e;
        e.a = std::uint32_t(pair >> 32);
        e.b = std::uint32_t(pair & 0xffffffffu);
        for (; i < keys.size() && keys[i].first == pair; ++i) {
            ++e.uses;
            e.forward += int(keys[i].second);
        }
        edges.push_back(e);
    }
    return edges;
}

// Vertex → corners (face, position) in compressed rows.
struct VertexCorners {
    std::vector<std::size_t> begin;  // size V + 1
    std::vector<std::array<std::uint32_t, 2>> corner;  // (prev, next) vertex
};

VertexCorners vertex_corners(const IndexedMesh& m) {
    VertexCorners vc;
    const std::size_t nv = m.points_world.size();
    vc.begin.assign(nv + 1, 0);
    for_each_face(m, [&](std::uint32_t, std::span<const std::uint32_t> f) {
        for (std::uint32_t v : f) ++vc.begin[v + 1];
    });
    std::partial_sum(vc.begin.begin(), vc.begin.end(), vc.begin.begin());
    vc.corner.resize(vc.begin[nv]);
    std::vector<std::size_t> fill(vc.begin.begin(), vc.begin.end() - 1);
    for_each_face(m, [&](std::uint32_t, std::span<const std::uint32_t> f) {
        const std::size_t n = f.size();
        for (std::size_t i = 0; i < n; ++i)
            vc.corner[fill[f[i]]++] = {f[(i + n - 1) % n], f[(i + 1) % n]};
    });
    return vc;
}

// Components of the link of one vertex (nodes: its neighbours; edges: the
// (prev, next) pair of each corner).
std::size_t link_components(std::span<const std::array<std::uint32_t, 2>> c) {
    std::vector<std::uint32_t> nodes;
    nodes.reserve(2 * c.size());
    for (const auto& [p, n] : c) {
        nodes.push_back(p);
        nodes.push_back(n);
    }
    std::sort(nodes.begin(), nodes.end());
    nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
    const auto local = [&](std::uint32_t v) {
        return std::uint32_t(std::lower_bound(nodes.begin(), nodes.end(), v) -
                             nodes.begin());
    };
    UnionFind uf(nodes.size());
    for (const auto& [p, n] : c) uf.unite(local(p), local(n));
    std::size_t roots = 0;
    for (std::uint32_t i = 0; i < nodes.size(); ++i) roots += (uf.find(i) == i);
    return roots;
}

// Canonical vertex per position: the smallest index at the same position.
std::vector<std::uint32_t> canonical_vertices(const IndexedMesh& m,
                                              std::size_t* coincident) {
    const auto& P = m.points_world;
    std::vector<std::uint32_t> order(P.size());
    std::iota(order.begin(), order.end(), std::uint32_t{0});
    const auto key = [&](std::uint32_t i) {
        return std::array<double, 3>{P[i].x(), P[i].y(), P[i].z()};
    };
    std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
        const auto ka = key(a), kb = key(b);
        return ka != kb ? ka < kb : a < b;
    });
    std::vector<std::uint32_t> canon(P.size());
    *coincident = 0;
    for (std::size_t i = 0; i < order.size(); ++i) {
        if (i > 0 && key(order[i]) == key(order[i - 1])) {
            canon[order[i]] = canon[order[i - 1]];
            ++*coincident;
        } else {
            canon[order[i]] = order[i];
        }
    }
    return canon;
}

TopologyReport score_topology(const IndexedMesh& m, ExecutionPolicy policy,
                              std::vector<EdgeRecord>* edges_out) {
    TopologyReport r;
    const auto& P = m.points_world;
    r.vertices = P.size();
    r.triangles = m.triangles.size();
    r.quads = m.quads.size();
    r.faces = m.face_count();

    // 1. Referenced vertices, repeated indices, zero-area faces, area.
    std::vector<bool> used(P.size(), false);
    for_each_face(m, [&](std::uint32_t, std::span<const std::uint32_t> f) {
        std::array<std::uint32_t, 4> s{};
        std::copy(f.begin(), f.end(), s.begin());
        std::sort(s.begin(), s.begin() + std::ptrdiff_t(f.size()));
        const bool repeated =
            std::adjacent_find(s.begin(), s.begin() + std::ptrdiff_t(f.size())) !=
            s.begin() + std::ptrdiff_t(f.size());
        r.repeated_index_faces += repeated;
        Vector3d newell = Vector3d::Zero();
        double longest2 = 0.0;
        for (std::size_t i = 0; i < f.size(); ++i) {
            used[f[i]] = true;
            const Vector3d& a = P[f[i]];
            const Vector3d& b = P[f[(i + 1) % f.size()]];
            longest2 = std::max(longest2, (b - a).squaredNorm());
            if (i >= 1 && i + 1 < f.size())
                newell += (a - P[f[0]]).cross(b - P[f[0]]);
        }
        const double area = 0.5 * newell.norm();
        r.area_world += area;
        r.zero_area_faces +=
            (repeated || area <= kDegenerateRelativeArea * longest2);
    });
    r.referenced_vertices =
        std::size_t(std::count(used.begin(), used.end(), true));
    r.isolated_vertices = r.vertices - r.referenced_vertices;

    // 2. Edges: uses and directions.
    std::vector<EdgeRecord> edges = collect_edges(m);
    r.edges = edges.size();
    UnionFind boundary(P.size());
    std::vector<bool> on_boundary(P.size(), false);
    for (const EdgeRecord& e : edges) {
        if (e.uses == 1) {
            ++r.boundary_edges;
            boundary.unite(e.a, e.b);
            on_boundary[e.a] = on_boundary[e.b] = true;
        }
        r.non_manifold_edges += (e.uses > 2);
        r.inconsistently_oriented_edges += (e.uses == 2 && e.forward != 1);
    }
    for (std::uint32_t v = 0; v < P.size(); ++v)
        r.boundary_loops += (on_boundary[v] && boundary.find(v) == v);

    // 3. Non-manifold (pinched) vertices from their links, in parallel.
    const VertexCorners vc = vertex_corners(m);
    r.non_manifold_vertices = parallel_reduce(
        policy, P.size(), kGrain, std::size_t{0},
        [&](std::size_t b, std::size_t e) {
            std::size_t n = 0;
            for (std::size_t v = b; v < e; ++v) {
                const std::span<const std::array<std::uint32_t, 2>> c(
                    vc.corner.data() + vc.begin[v], vc.begin[v + 1] - vc.begin[v]);
                n += (!c.empty() && link_components(c) > 1);
            }
            return n;
        },
        [](std::size_t a, std::size_t b) { return a + b; });

    // 4. Components (faces linked through vertices).
    UnionFind comp(P.size());
    for_each_face(m, [&](std::uint32_t, std::span<const std::uint32_t> f) {
        for (std::uint32_t v : f) comp.unite(v, f[0]);
    });
    for (std::uint32_t v = 0; v < P.size(); ++v)
        r.components += (used[v] && comp.find(v) == v);

    // 5. χ and genus.
    r.euler_characteristic = static_cast<long long>(r.referenced_vertices) -
                             static_cast<long long>(r.edges) +
                             static_cast<long long>(r.faces);
    r.is_closed = r.boundary_edges == 0 && r.non_manifold_edges == 0;
    for (const EdgeRecord& e : edges) r.is_closed = r.is_closed && e.uses == 2;
    r.is_oriented_two_manifold =
        r.non_manifold_edges == 0 && r.non_manifold_vertices == 0 &&
        r.inconsistently_oriented_edges == 0 && r.repeated_index_faces == 0;
    if (r.is_oriented_two_manifold) {
        const long long twice_g = 2 * static_cast<long long>(r.components) -
                                  static_cast<long long>(r.boundary_loops) -
                                  r.euler_characteristic;
        if (twice_g >= 0 && twice_g % 2 == 0) r.genus = twice_g / 2;
    }

    // 6. Duplicate faces (same vertex set) and coincident vertices.
    std::vector<std::array<std::uint32_t, 4>> sorted_faces;
    sorted_faces.reserve(r.faces);
    for_each_face(m, [&](std::uint32_t, std::span<const std::uint32_t> f) {
        std::array<std::uint32_t, 4> s{};
        s.fill(std::numeric_limits<std::uint32_t>::max());
        std::copy(f.begin(), f.end(), s.begin());
        std::sort(s.begin(), s.end());
        sorted_faces.push_back(s);
    });
    std::sort(sorted_faces.begin(), sorted_faces.end());
    for (std::size_t i = 1; i < sorted_faces.size(); ++i)
        r.duplicate_faces += (sorted_faces[i] == sorted_faces[i - 1]);
    canonical_vertices(m, &r.coincident_vertices);

    if (edges_out) *edges_out = std::move(edges);
    return r;
}


}  // namespace isoray::detail
