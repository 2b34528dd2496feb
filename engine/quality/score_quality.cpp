#include "engine/quality/score_quality.h"
#include "engine/detail/union_find.h"
#include "engine/mesh/triangles_intersect.h"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/box_intersection_d.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <numeric>
#include <span>
#include <functional>
#include <utility>

#include "engine/cell/cell_field.h"
#include "engine/cell/cube.h"
#include "engine/exceptions.h"
#include "engine/volume/generate_volume.h"
#include "engine/mesh/split_quads.h"

namespace isoray {

namespace {

using Eigen::Vector3d;
using Tri = std::array<std::uint32_t, 3>;
using Clock = std::chrono::steady_clock;

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CPoint = Kernel::Point_3;
using CTriangle = Kernel::Triangle_3;
using CSegment = Kernel::Segment_3;
using TriangleIter = std::vector<CTriangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIter>;
using AabbTree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

// Items per task for the per-point and per-triangle loops: each item costs
// a few µs (a Newton projection or a tree query), so 1024 items amortise the
// task overhead while leaving enough chunks for 2–16 threads on 10⁵+ items.
constexpr std::size_t kGrain = 1024;

constexpr double kRad2Deg = 180.0 / std::numbers::pi;
constexpr double kDegenerateRelativeArea = 1e-12;
constexpr int kMaxNewtonSteps = 32;
constexpr double kNewtonToleranceVoxels = 1e-9;
constexpr double kFiniteDifferenceVoxels = 1e-5;
constexpr int kMinAngleBins = 60;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

CPoint to_cgal(const Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// --- triangle geometry ----------------------------------------------------

struct TriangleShape {
    double min_angle = 0.0;  // degrees
    double max_angle = 180.0;
    double mean_ratio = 0.0;
    double radius_ratio = 0.0;
};

TriangleShape triangle_shape(const Vector3d& a, const Vector3d& b,
                             const Vector3d& c) {
    const Vector3d ab = b - a, bc = c - b, ca = a - c;
    const double twice_area = ab.cross(-ca).norm();
    TriangleShape s;
    if (!(twice_area > 0.0)) return s;
    // atan2(|u × v|, u · v) is accurate for angles near 0° and 180°.
    const auto angle = [](const Vector3d& u, const Vector3d& v) {
        return std::atan2(u.cross(v).norm(), u.dot(v)) * kRad2Deg;
    };
    const double A = angle(ab, -ca), B = angle(bc, -ab), C = angle(ca, -bc);
    s.min_angle = std::min({A, B, C});
    s.max_angle = std::max({A, B, C});
    const double l0 = ab.norm(), l1 = bc.norm(), l2 = ca.norm();
    const double area = 0.5 * twice_area;
    s.mean_ratio = 4.0 * std::sqrt(3.0) * area /
                   (ab.squaredNorm() + bc.squaredNorm() + ca.squaredNorm());
    const double semi = 0.5 * (l0 + l1 + l2);
    // 2r/R with r = A/s and R = l0·l1·l2/(4A).
    s.radius_ratio = 8.0 * area * area / (semi * l0 * l1 * l2);
    return s;
}

// Triangles of the mesh: its triangles, then two per quad split as
// split_quads splits them. `face_of[t]` is the face.
struct TriangleSoup {
    std::vector<Tri> tris;
    std::vector<std::uint32_t> face_of;
};

TriangleSoup triangulate(const IndexedMesh& m) {
    TriangleSoup s;
    s.tris.reserve(m.triangles.size() + 2 * m.quads.size());
    s.face_of.reserve(s.tris.capacity());
    std::uint32_t f = 0;
    for (const auto& t : m.triangles) {
        s.tris.push_back(t);
        s.face_of.push_back(f++);
    }
    const auto& P = m.points_world;
    for (const auto& q : m.quads) {
        if (!splits_along_ac(P[q[0]], P[q[1]], P[q[2]], P[q[3]])) {
            s.tris.push_back({q[1], q[2], q[3]});
            s.tris.push_back({q[1], q[3], q[0]});
        } else {
            s.tris.push_back({q[0], q[1], q[2]});
            s.tris.push_back({q[0], q[2], q[3]});
        }
        s.face_of.push_back(f);
        s.face_of.push_back(f++);
    }
    return s;
}

// Calls f(face_index, span of its vertex indices) for every face.
template <class F>
void for_each_face(const IndexedMesh& m, const F& f) {
    std::uint32_t i = 0;
    for (const auto& t : m.triangles) f(i++, std::span<const std::uint32_t>(t));
    for (const auto& q : m.quads) f(i++, std::span<const std::uint32_t>(q));
}

using detail::UnionFind;

// --- topology ---------------------------------------------------------------

struct EdgeRecord {
    std::uint32_t a = 0, b = 0;  // a ≤ b
    int uses = 0;
    int forward = 0;  // uses running a → b with a < b
};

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

// --- shape ------------------------------------------------------------------

ShapeReport score_shape(const IndexedMesh& m, const TriangleSoup& soup,
                        const std::vector<EdgeRecord>& edges, double voxel,
                        ExecutionPolicy policy) {
    ShapeReport r;
    const auto& P = m.points_world;
    const std::size_t nt = soup.tris.size();
    r.triangles = nt;
    std::vector<double> mn(nt), mx(nt), q(nt), rr(nt);
    parallel_for(policy, nt, kGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t t = b; t < e; ++t) {
            const Tri& tri = soup.tris[t];
            const TriangleShape s = triangle_shape(P[tri[0]], P[tri[1]], P[tri[2]]);
            mn[t] = s.min_angle;
            mx[t] = s.max_angle;
            q[t] = s.mean_ratio;
            rr[t] = s.radius_ratio;
        }
    });
    r.min_angle_histogram.assign(kMinAngleBins, 0);
    std::size_t below[4] = {0, 0, 0, 0};
    for (double a : mn) {
        below[0] += (a < 1.0);
        below[1] += (a < 10.0);
        below[2] += (a < 20.0);
        below[3] += (a < 30.0);
        const int bin = std::clamp(int(std::floor(a)), 0, kMinAngleBins - 1);
        ++r.min_angle_histogram[std::size_t(bin)];
    }
    const double pct = nt > 0 ? 100.0 / double(nt) : 0.0;
    r.percent_min_angle_below_1 = double(below[0]) * pct;
    r.percent_min_angle_below_10 = double(below[1]) * pct;
    r.percent_min_angle_below_20 = double(below[2]) * pct;
    r.percent_min_angle_below_30 = double(below[3]) * pct;
    r.min_angle_deg = summarize(mn);
    r.max_angle_deg = summarize(mx);
    r.mean_ratio = summarize(q);
    r.radius_ratio = summarize(rr);

    // Valence: distinct neighbours over the (non-loop) edges.
    std::vector<std::size_t> valence(P.size(), 0);
    std::vector<bool> used(P.size(), false);
    for_each_face(m, [&](std::uint32_t, std::span<const std::uint32_t> f) {
        for (std::uint32_t v : f) used[v] = true;
    });
    std::vector<double> lengths;
    lengths.reserve(edges.size());
    for (const EdgeRecord& e : edges) {
        lengths.push_back((P[e.a] - P[e.b]).norm() / voxel);
        if (e.a == e.b) continue;
        ++valence[e.a];
        ++valence[e.b];
    }
    for (std::size_t v = 0; v < P.size(); ++v) {
        if (!used[v]) continue;
        if (valence[v] >= r.valence_histogram.size())
            r.valence_histogram.resize(valence[v] + 1, 0);
        ++r.valence_histogram[valence[v]];
    }
    r.edge_length_voxels = summarize(lengths);
    return r;
}

// --- nearest-triangle queries (CGAL AABB tree) ----------------------------

class TriangleTree {
public:
    TriangleTree(const IndexedMesh& m, const TriangleSoup& soup) {
        const auto& P = m.points_world;
        for (const Tri& t : soup.tris) {
            CTriangle c(to_cgal(P[t[0]]), to_cgal(P[t[1]]), to_cgal(P[t[2]]));
            if (!c.is_degenerate()) tris_.push_back(c);
        }
        if (tris_.empty()) return;
        tree_.insert(tris_.begin(), tris_.end());
        tree_.build();
        tree_.accelerate_distance_queries();
        // The search structure is built lazily by the first query; make that
        // happen here, before concurrent queries.
        (void)tree_.squared_distance(tris_.front().vertex(0));
    }
    bool empty() const { return tris_.empty(); }
    double distance(const Vector3d& p) const {
        return std::sqrt(tree_.squared_distance(to_cgal(p)));
    }

private:
    std::vector<CTriangle> tris_;
    AabbTree tree_;
};

// Nearest reference-surface sample (CGAL kd-tree), the fallback upper bound
// of a point's distance to the surface.
class SampleTree {
public:
    explicit SampleTree(const std::vector<Vector3d>& samples) {
        std::vector<CPoint> pts;
        pts.reserve(samples.size());
        for (const Vector3d& p : samples) pts.push_back(to_cgal(p));
        tree_.insert(pts.begin(), pts.end());
        tree_.build();
    }
    bool empty() const { return tree_.size() == 0; }
    double distance(const Vector3d& p) const {
        const Search search(tree_, to_cgal(p), 1);
        return std::sqrt(search.begin()->second);
    }

private:
    using Search = CGAL::Orthogonal_k_neighbor_search<CGAL::Search_traits_3<Kernel>>;
    Search::Tree tree_;
};

// --- reference surfaces -------------------------------------------------------

// f − iso and its world gradient for any reference field.
struct FieldSample {
    double f = 0.0;
    Vector3d grad = Vector3d::Zero();
};

template <class T>
class TrilinearSampler {
public:
    TrilinearSampler(const VolumeView& v, double iso)
        : s_(v.samples<T>()), v_(v), iso_(iso) {}

    FieldSample operator()(const Vector3d& p_world) const {
        const VolumeGeometry& g = v_.geometry;
        Eigen::Vector3i c;
        Vector3d u;
        for (int a = 0; a < 3; ++a) {
            double x = (p_world[a] - g.origin_world[a]) / g.spacing_world[a];
            x = std::clamp(x, 0.0, double(g.dims[a] - 1));
            c[a] = std::min(int(std::floor(x)), g.dims[a] - 2);
            u[a] = x - double(c[a]);
        }
        CellValues t{};
        for (int k = 0; k < 8; ++k) {
            const auto& o = cube::kCornerOffset[std::size_t(k)];
            t[std::size_t(k)] =
                double(s_[v_.index(c.x() + o[0], c.y() + o[1], c.z() + o[2])]) -
                iso_;
        }
        FieldSample r;
        r.f = trilinear(t, u);
        r.grad = trilinear_gradient(trilinear_monomials(t), u)
                     .cwiseQuotient(g.spacing_world);
        return r;
    }

private:
    std::span<const T> s_;
    VolumeView v_;
    double iso_;
};

using FieldFn = std::function<FieldSample(const Vector3d&)>;

FieldFn analytic_sampler(const AnalyticField& field, double iso, double voxel) {
    const double h = kFiniteDifferenceVoxels * voxel;
    return [&field, iso, h](const Vector3d& p) {
        FieldSample r;
        r.f = field.value(p) - iso;
        for (int a = 0; a < 3; ++a) {
            Vector3d d = Vector3d::Zero();
            d[a] = h;
            r.grad[a] = (field.value(p + d) - field.value(p - d)) / (2.0 * h);
        }
        return r;
    };
}

struct Projection {
    Vector3d q;
    double distance = 0.0;  // world
    bool converged = false;  // q lies on the surface
};

// Along the line p + t·d (d unit, world), the nearest sign change of the
// field within ±radius, refined by bisection; |t| bounds the distance.
std::optional<Vector3d> bracket_along(const FieldFn& field, const Vector3d& p,
                                      const Vector3d& d, double radius,
                                      double step) {
    const double f0 = field(p).f;
    if (f0 == 0.0) return p;
    for (double t = step; t <= radius; t += step) {
        for (double sgn : {1.0, -1.0}) {
            const double ft = field(p + sgn * t * d).f;
            if ((ft >= 0.0) == (f0 >= 0.0)) continue;
            double lo = sgn * (t - step), hi = sgn * t;
            for (int i = 0; i < 50; ++i) {
                const double mid = 0.5 * (lo + hi);
                if ((field(p + mid * d).f >= 0.0) == (f0 >= 0.0)) lo = mid;
                else hi = mid;
            }
            return p + hi * d;
        }
    }
    return std::nullopt;
}

Projection newton_project(const FieldFn& field, const Vector3d& p,
                          double voxel) {
    // 1. Damped Newton along the gradient: a step is halved until |f|
    //    decreases (the trilinear gradient jumps across cell faces, where a
    //    full step can overshoot into a neighbouring sheet).
    Vector3d q = p;
    FieldSample s = field(q);
    for (int step = 0; step <= kMaxNewtonSteps; ++step) {
        const double g2 = s.grad.squaredNorm();
        if (!(g2 > 0.0)) break;
        if (std::abs(s.f) / std::sqrt(g2) < kNewtonToleranceVoxels * voxel)
            return {q, (q - p).norm(), true};
        Vector3d delta = (s.f / g2) * s.grad;
        bool improved = false;
        for (int halving = 0; halving < 12 && !improved; ++halving) {
            const FieldSample t = field(q - delta);
            if (std::abs(t.f) < std::abs(s.f)) {
                q -= delta;
                s = t;
                improved = true;
            } else {
                delta *= 0.5;
            }
        }
        if (!improved) break;
    }
    // 2. Fallback: the nearest sign change along the gradient direction at p
    //    (within 4 voxels), refined by bisection: a point on the surface, so
    //    its distance bounds the true one from above.
    const FieldSample s0 = field(p);
    if (s0.grad.norm() > 0.0)
        if (const auto hit = bracket_along(field, p, s0.grad.normalized(),
                                           4.0 * voxel, 0.05 * voxel))
            return {*hit, (*hit - p).norm(), true};
    // 3. Nothing found: the first-order estimate, flagged as failed.
    const double g = s0.grad.norm();
    return {p, g > 0.0 ? std::abs(s0.f) / g : 0.0, false};
}

DistanceStats distance_stats(const std::vector<double>& d,
                             std::size_t failed) {
    DistanceStats s;
    s.samples = d.size();
    s.failed = failed;
    double sum = 0.0, sum2 = 0.0;
    for (double x : d) {
        s.max = std::max(s.max, x);
        sum += x;
        sum2 += x * x;
    }
    if (!d.empty()) {
        s.mean = sum / double(d.size());
        s.rms = std::sqrt(sum2 / double(d.size()));
    }
    return s;
}

// Grid-edge crossings of the volume (points exactly on its trilinear
// isosurface), ordered by sample then axis.
template <class T>
std::vector<Vector3d> grid_crossings(const VolumeView& v, double iso) {
    const std::span<const T> s = v.samples<T>();
    const Eigen::Vector3i d = v.dims();
    std::vector<Vector3d> out;
    for (int k = 0; k < d.z(); ++k)
        for (int j = 0; j < d.y(); ++j)
            for (int i = 0; i < d.x(); ++i) {
                const double a = double(s[v.index(i, j, k)]);
                const int ijk[3] = {i, j, k};
                for (int axis = 0; axis < 3; ++axis) {
                    if (ijk[axis] + 1 >= d[axis]) continue;
                    int n[3] = {i, j, k};
                    ++n[axis];
                    const double b = double(s[v.index(n[0], n[1], n[2])]);
                    if ((a >= iso) == (b >= iso)) continue;
                    Vector3d x(i, j, k);
                    x[axis] += (iso - a) / (b - a);
                    out.push_back(v.to_world(x));
                }
            }
    return out;
}

using ValueFn = std::function<double(const Vector3d&)>;

struct AccuracyInputs {
    const IndexedMesh& mesh;
    const TriangleSoup& soup;
    const TriangleTree& tree;
    const std::vector<bool>& referenced;
    double voxel;
    ExecutionPolicy policy;
};

// One accuracy report for `field` (f − iso and gradient). `exact_sdf`, when
// set, gives f − iso of an exact SDF and replaces Newton for distances;
// `surface` holds the reference surface samples.
AccuracyReport score_accuracy(const AccuracyInputs& in, const FieldFn& field,
                              const ValueFn& exact_sdf,
                              const std::vector<Vector3d>& surface) {
    AccuracyReport r;
    r.exact_distance = bool(exact_sdf);
    const SampleTree samples(surface);
    const auto& P = in.mesh.points_world;
    const double voxel = in.voxel;
    const auto dist = [&](const Vector3d& p, bool* failed) {
        if (exact_sdf) {
            *failed = false;
            return std::abs(exact_sdf(p)) / voxel;
        }
        const Projection pr = newton_project(field, p, voxel);
        if (pr.converged) {
            *failed = false;
            return samples.empty() ? pr.distance / voxel
                                   : std::min(pr.distance, samples.distance(p)) / voxel;
        }
        *failed = true;
        return (samples.empty() ? pr.distance : samples.distance(p)) / voxel;
    };

    // 1. Vertices.
    std::vector<std::uint32_t> verts;
    for (std::uint32_t v = 0; v < P.size(); ++v)
        if (in.referenced[v]) verts.push_back(v);
    std::vector<double> dv(verts.size());
    std::vector<std::uint8_t> fv(verts.size(), 0);
    parallel_for(in.policy, verts.size(), kGrain,
                 [&](std::size_t b, std::size_t e) {
                     for (std::size_t i = b; i < e; ++i) {
                         bool failed = false;
                         dv[i] = dist(P[verts[i]], &failed);
                         fv[i] = failed;
                     }
                 });
    r.vertex = distance_stats(
        dv, std::size_t(std::count(fv.begin(), fv.end(), std::uint8_t{1})));

    // 2. Face samples and normals.
    static constexpr std::array<std::array<double, 3>, 4> kBary = {{
        {1.0 / 3, 1.0 / 3, 1.0 / 3},
        {4.0 / 6, 1.0 / 6, 1.0 / 6},
        {1.0 / 6, 4.0 / 6, 1.0 / 6},
        {1.0 / 6, 1.0 / 6, 4.0 / 6},
    }};
    const std::size_t nt = in.soup.tris.size();
    std::vector<double> df(kBary.size() * nt);
    std::vector<std::uint8_t> ff(df.size(), 0);
    std::vector<double> dev(nt, -1.0);
    parallel_for(in.policy, nt, kGrain, [&](std::size_t b, std::size_t e) {
        for (std::size_t t = b; t < e; ++t) {
            const Tri& tri = in.soup.tris[t];
            const Vector3d &A = P[tri[0]], &B = P[tri[1]], &C = P[tri[2]];
            for (std::size_t s = 0; s < kBary.size(); ++s) {
                const Vector3d x =
                    kBary[s][0] * A + kBary[s][1] * B + kBary[s][2] * C;
                bool failed = false;
                df[kBary.size() * t + s] = dist(x, &failed);
                ff[kBary.size() * t + s] = failed;
            }
            const Vector3d n = (B - A).cross(C - A);
            const Vector3d g = field((A + B + C) / 3.0).grad;
            if (n.norm() > 0.0 && g.norm() > 0.0) {
                const double c = std::clamp(
                    n.normalized().dot(-g.normalized()), -1.0, 1.0);
                dev[t] = std::acos(c) * kRad2Deg;
            }
        }
    });
    r.mesh_to_surface = distance_stats(
        df, std::size_t(std::count(ff.begin(), ff.end(), std::uint8_t{1})));
    std::vector<double> devs;
    devs.reserve(nt);
    for (double d : dev)
        if (d >= 0.0) {
            devs.push_back(d);
            r.flipped_faces += (d > 90.0);
        }
    r.normal_deviation_deg = summarize(devs);

    // 3. Surface samples → mesh.
    std::vector<double> ds;
    if (!in.tree.empty()) {
        ds.resize(surface.size());
        parallel_for(in.policy, surface.size(), kGrain,
                     [&](std::size_t b, std::size_t e) {
                         for (std::size_t i = b; i < e; ++i)
                             ds[i] = in.tree.distance(surface[i]) / voxel;
                     });
    }
    r.surface_to_mesh = distance_stats(ds, 0);

    // 4. Pooled two-sided.
    std::vector<double> both = df;
    both.insert(both.end(), ds.begin(), ds.end());
    r.two_sided =
        distance_stats(both, r.mesh_to_surface.failed);
    return r;
}

// --- self-intersections -------------------------------------------------------

SelfIntersectionReport score_self_intersections(const IndexedMesh& m,
                                                const TriangleSoup& soup) {
    SelfIntersectionReport r;
    r.checked = true;
    const auto& P = m.points_world;
    std::size_t coincident = 0;
    const std::vector<std::uint32_t> canon = canonical_vertices(m, &coincident);

    // Boxes carry a pointer to their triangle, which is also their id
    // (ID_FROM_HANDLE: no global id counter, safe for concurrent calls).
    using Box = CGAL::Box_intersection_d::Box_with_handle_d<
        double, 3, const CTriangle*, CGAL::Box_intersection_d::ID_FROM_HANDLE>;
    std::vector<CTriangle> ctri(soup.tris.size());
    std::vector<Box> boxes;
    boxes.reserve(soup.tris.size());
    for (std::size_t t = 0; t < soup.tris.size(); ++t) {
        const Tri& tri = soup.tris[t];
        ctri[t] = CTriangle(to_cgal(P[tri[0]]), to_cgal(P[tri[1]]),
                            to_cgal(P[tri[2]]));
        if (!ctri[t].is_degenerate()) boxes.emplace_back(ctri[t].bbox(), &ctri[t]);
    }

    std::vector<std::pair<std::uint32_t, std::uint32_t>> hits;
    const auto test = [&](const Box& ba, const Box& bb) {
        ++r.candidate_pairs;
        const std::size_t ta = std::size_t(ba.handle() - ctri.data());
        const std::size_t tb = std::size_t(bb.handle() - ctri.data());
        if (soup.face_of[ta] == soup.face_of[tb]) return;
        const Tri& a = soup.tris[ta];
        const Tri& b = soup.tris[tb];
        std::array<int, 3> shared_a{-1, -1, -1};
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                if (canon[a[std::size_t(i)]] == canon[b[std::size_t(j)]])
                    shared_a[std::size_t(i)] = j;
        const bool hit = triangles_intersect(
            {P[a[0]], P[a[1]], P[a[2]]}, {P[b[0]], P[b[1]], P[b[2]]}, shared_a);
        if (hit)
            hits.emplace_back(std::min(soup.face_of[ta], soup.face_of[tb]),
                              std::max(soup.face_of[ta], soup.face_of[tb]));
    };
    CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), test);

    std::sort(hits.begin(), hits.end());
    hits.erase(std::unique(hits.begin(), hits.end()), hits.end());
    r.intersecting_face_pairs = hits.size();
    std::vector<std::uint32_t> faces;
    for (const auto& [a, b] : hits) {
        faces.push_back(a);
        faces.push_back(b);
    }
    std::sort(faces.begin(), faces.end());
    r.faces_involved = std::size_t(
        std::unique(faces.begin(), faces.end()) - faces.begin());
    r.pairs = std::move(hits);
    return r;
}

void validate(const IndexedMesh& m, const QualityParams& p) {
    const std::size_t nv = m.points_world.size();
    if (nv > std::numeric_limits<std::uint32_t>::max())
        throw InvalidInput("score: more than 2^32 - 1 vertices");
    for (const Vector3d& x : m.points_world)
        if (!x.allFinite())
            throw InvalidInput("score: mesh has a non-finite vertex position");
    for_each_face(m, [&](std::uint32_t f, std::span<const std::uint32_t> idx) {
        for (std::uint32_t v : idx)
            if (v >= nv)
                throw InvalidInput("score: face " + std::to_string(f) +
                                   " references vertex " + std::to_string(v) +
                                   " of " + std::to_string(nv));
    });
    if (!std::isfinite(p.isovalue))
        throw InvalidInput("score: the isovalue must be finite");
    if (p.voxel_world && !(std::isfinite(*p.voxel_world) && *p.voxel_world > 0))
        throw InvalidInput("score: voxel size must be finite and > 0");
    if (p.volume) {
        if (p.volume->data == nullptr)
            throw InvalidInput("score: reference volume has no data");
        const Eigen::Vector3i& d = p.volume->dims();
        if (d.minCoeff() < 2)
            throw InvalidInput(
                "score: reference volume needs >= 2 samples per axis");
    }
    if (p.field && !p.field->value)
        throw InvalidInput("score: analytic field has no function");
}

}  // namespace

Summary summarize(std::vector<double>& values) {
    Summary s;
    s.count = values.size();
    if (values.empty()) return s;
    std::sort(values.begin(), values.end());
    const auto rank = [&](double pct) {
        const double r = std::ceil(pct / 100.0 * double(values.size()));
        const std::size_t i = std::size_t(std::max(r, 1.0)) - 1;
        return values[std::min(i, values.size() - 1)];
    };
    s.min = values.front();
    s.max = values.back();
    s.p1 = rank(1.0);
    s.p5 = rank(5.0);
    s.median = rank(50.0);
    s.mean = std::accumulate(values.begin(), values.end(), 0.0) /
             double(values.size());
    return s;
}

std::optional<AnalyticField> analytic_field_for(std::string_view spec) {
    if (!is_generator_spec(spec)) return std::nullopt;
    const std::string s(spec);
    const std::string name = s.substr(4, s.find(':', 4) - 4);
    if (name == "random") return std::nullopt;
    // Fails early (InvalidInput) for an unknown generator.
    (void)generator_field(s, Vector3d::Zero());
    AnalyticField f;
    f.value = [s](const Vector3d& p) { return generator_field(s, p); };
    f.is_exact_sdf = (name == "sphere" || name == "torus");
    f.name = s;
    return f;
}

QualityReport score_quality(const IndexedMesh& mesh,
                            const QualityParams& params) {
    validate(mesh, params);
    QualityReport r;
    if (params.volume)
        r.voxel_world = params.volume->geometry.spacing_world.minCoeff();
    else if (params.voxel_world)
        r.voxel_world = *params.voxel_world;

    // 1. Topology and counts.
    auto t0 = Clock::now();
    std::vector<EdgeRecord> edges;
    r.topology = score_topology(mesh, params.policy, &edges);
    r.timings.topology_seconds = seconds_since(t0);

    // 2. Triangle shape (quads split by the better diagonal).
    t0 = Clock::now();
    const TriangleSoup soup = triangulate(mesh);
    r.shape = score_shape(mesh, soup, edges, r.voxel_world, params.policy);
    r.timings.shape_seconds = seconds_since(t0);

    // 3. Accuracy against the trilinear surface and the analytic field.
    t0 = Clock::now();
    if (params.volume || params.field) {
        std::vector<bool> referenced(mesh.points_world.size(), false);
        for_each_face(mesh, [&](std::uint32_t, std::span<const std::uint32_t> f) {
            for (std::uint32_t v : f) referenced[v] = true;
        });
        const TriangleTree tree(mesh, soup);
        const AccuracyInputs in{mesh, soup, tree, referenced, r.voxel_world,
                                params.policy};
        std::vector<Vector3d> crossings;
        if (params.volume) {
            const VolumeView& v = *params.volume;
            dispatch_dtype(v.dtype, [&](auto tag) {
                using T = decltype(tag);
                const TrilinearSampler<T> sampler(v, params.isovalue);
                crossings = grid_crossings<T>(v, params.isovalue);
                const FieldFn fn = [&sampler](const Vector3d& p) {
                    return sampler(p);
                };
                r.trilinear = score_accuracy(in, fn, ValueFn{}, crossings);
                r.trilinear->reference = "trilinear";
            });
        }
        if (params.field) {
            const FieldFn fn =
                analytic_sampler(*params.field, params.isovalue, r.voxel_world);
            // Reference samples on the analytic surface: the trilinear
            // crossings projected onto it.
            std::vector<Vector3d> surface(crossings.size());
            std::vector<std::uint8_t> ok(crossings.size(), 0);
            parallel_for(params.policy, crossings.size(), kGrain,
                         [&](std::size_t b, std::size_t e) {
                             for (std::size_t i = b; i < e; ++i) {
                                 const Projection pr = newton_project(
                                     fn, crossings[i], r.voxel_world);
                                 surface[i] = pr.q;
                                 ok[i] = pr.converged;
                             }
                         });
            std::vector<Vector3d> kept;
            for (std::size_t i = 0; i < surface.size(); ++i)
                if (ok[i]) kept.push_back(surface[i]);
            ValueFn exact;
            if (params.field->is_exact_sdf) {
                const AnalyticField& f = *params.field;
                const double iso = params.isovalue;
                exact = [&f, iso](const Vector3d& p) { return f.value(p) - iso; };
            }
            r.analytic = score_accuracy(in, fn, exact, kept);
            r.analytic->reference = params.field->name;
            r.analytic->surface_to_mesh.failed = surface.size() - kept.size();
        }
    }
    r.timings.accuracy_seconds = seconds_since(t0);

    // 4. Self-intersections.
    t0 = Clock::now();
    if (params.check_self_intersections)
        r.self_intersections = score_self_intersections(mesh, soup);
    r.timings.self_intersection_seconds = seconds_since(t0);
    return r;
}

}  // namespace isoray
