#include "engine/quality/detail/scoring.h"

#include "engine/cell/cell_field.h"

namespace isoray::detail {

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
        // The ⌈0.99·n⌉-th smallest (1-based).
        std::vector<double> sorted = d;
        const std::size_t rank = std::max<std::size_t>(
            std::size_t(std::ceil(0.99 * double(d.size()))), 1);
        std::nth_element(sorted.begin(), sorted.begin() + std::ptrdiff_t(rank - 1), sorted.end());
        s.p99 = sorted[rank - 1];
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
                    x[axis] += edge_root(a - iso, b - iso);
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


// Step 3 of score_quality: r.trilinear against the volume's trilinear
// surface, r.analytic against the analytic field, as params asks.
void score_references(const IndexedMesh& mesh, const TriangleSoup& soup,
                      const QualityParams& params, QualityReport& r) {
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
}

}  // namespace isoray::detail
