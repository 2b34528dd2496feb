#pragma once
// Test oracle: exact point-to-mesh distance (closest point on each
// triangle, by its Voronoi regions), accelerated by a uniform bucket grid
// over the triangles' bounding boxes; and sample points on a mesh's faces.
// Independent of the engine: used to measure two-sided mesh distances.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "engine/mesh/indexed_mesh.h"

namespace isoray::test {

// Distance from p to triangle abc.
inline double point_triangle_distance(const Eigen::Vector3d& p,
                                      const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b,
                                      const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = ab.dot(ap), d2 = ac.dot(ap);
    if (d1 <= 0 && d2 <= 0) return ap.norm();
    const Eigen::Vector3d bp = p - b;
    const double d3 = ab.dot(bp), d4 = ac.dot(bp);
    if (d3 >= 0 && d4 <= d3) return bp.norm();
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return (p - (a + ab * (d1 / (d1 - d3)))).norm();
    const Eigen::Vector3d cp = p - c;
    const double d5 = ab.dot(cp), d6 = ac.dot(cp);
    if (d6 >= 0 && d5 <= d6) return cp.norm();
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return (p - (a + ac * (d2 / (d2 - d6)))).norm();
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0)
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))))
            .norm();
    const double denom = 1.0 / (va + vb + vc);
    return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

inline std::vector<std::array<std::uint32_t, 3>> all_triangles(
    const IndexedMesh& m) {
    std::vector<std::array<std::uint32_t, 3>> t = m.triangles;
    for (const auto& q : m.quads) {
        t.push_back({q[0], q[1], q[2]});
        t.push_back({q[0], q[2], q[3]});
    }
    return t;
}

// Nearest-distance queries against one mesh (world units).
class MeshDistance {
public:
    MeshDistance(const IndexedMesh& m, double bucket) : m_(m), h_(bucket) {
        tris_ = all_triangles(m);
        lo_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
        Eigen::Vector3d hi = -lo_;
        for (const auto& p : m.points_world) {
            lo_ = lo_.cwiseMin(p);
            hi = hi.cwiseMax(p);
        }
        for (int a = 0; a < 3; ++a)
            n_[a] = std::max(1, int(std::ceil((hi[a] - lo_[a]) / h_)) + 1);
        start_.assign(std::size_t(n_[0]) * n_[1] * n_[2] + 1, 0);
        const auto range = [&](std::size_t t, int* c0, int* c1) {
            Eigen::Vector3d bl = m.points_world[tris_[t][0]], bh = bl;
            for (int k = 1; k < 3; ++k) {
                bl = bl.cwiseMin(m.points_world[tris_[t][std::size_t(k)]]);
                bh = bh.cwiseMax(m.points_world[tris_[t][std::size_t(k)]]);
            }
            for (int a = 0; a < 3; ++a) {
                c0[a] = cell(bl[a], a);
                c1[a] = cell(bh[a], a);
            }
        };
        for (int pass = 0; pass < 2; ++pass) {
            std::vector<std::size_t> cursor;
            if (pass == 1) {
                for (std::size_t i = 1; i < start_.size(); ++i)
                    start_[i] += start_[i - 1];
                items_.assign(start_.back(), 0);
                cursor.assign(start_.begin(), start_.end() - 1);
            }
            for (std::size_t t = 0; t < tris_.size(); ++t) {
                int c0[3], c1[3];
                range(t, c0, c1);
                for (int z = c0[2]; z <= c1[2]; ++z)
                    for (int y = c0[1]; y <= c1[1]; ++y)
                        for (int x = c0[0]; x <= c1[0]; ++x) {
                            const std::size_t b = index(x, y, z);
                            if (pass == 0) ++start_[b + 1];
                            else items_[cursor[b]++] = std::uint32_t(t);
                        }
            }
        }
    }

    // Distance from p to the mesh; searches rings of buckets until the best
    // distance found is below the ring's inner radius.
    double operator()(const Eigen::Vector3d& p) const {
        int c[3];
        for (int a = 0; a < 3; ++a) c[a] = cell(p[a], a);
        double best = std::numeric_limits<double>::infinity();
        const int max_ring = std::max({n_[0], n_[1], n_[2]});
        for (int r = 0; r <= max_ring; ++r) {
            for (int z = c[2] - r; z <= c[2] + r; ++z)
                for (int y = c[1] - r; y <= c[1] + r; ++y)
                    for (int x = c[0] - r; x <= c[0] + r; ++x) {
                        if (std::max({std::abs(x - c[0]), std::abs(y - c[1]),
                                      std::abs(z - c[2])}) != r)
                            continue;
                        if (x < 0 || y < 0 || z < 0 || x >= n_[0] ||
                            y >= n_[1] || z >= n_[2])
                            continue;
                        const std::size_t b = index(x, y, z);
                        for (std::size_t i = start_[b]; i < start_[b + 1]; ++i) {
                            const auto& t = tris_[items_[i]];
                            best = std::min(
                                best, point_triangle_distance(
                                          p, m_.points_world[t[0]],
                                          m_.points_world[t[1]],
                                          m_.points_world[t[2]]));
                        }
                    }
            // Points outside ring r are at least r·h away from p's bucket.
            if (best <= double(r) * h_) break;
        }
        return best;
    }

private:
    int cell(double x, int a) const {
        return std::clamp(int(std::floor((x - lo_[a]) / h_)), 0, n_[a] - 1);
    }
    std::size_t index(int x, int y, int z) const {
        return (std::size_t(z) * std::size_t(n_[1]) + std::size_t(y)) *
                   std::size_t(n_[0]) +
               std::size_t(x);
    }
    const IndexedMesh& m_;
    double h_;
    std::vector<std::array<std::uint32_t, 3>> tris_;
    Eigen::Vector3d lo_;
    int n_[3] = {1, 1, 1};
    std::vector<std::size_t> start_;
    std::vector<std::uint32_t> items_;
};

// Points on every face: the vertices' barycentric lattice with `k`
// subdivisions per edge (k = 4: 15 points per triangle, corners included).
inline std::vector<Eigen::Vector3d> face_samples(const IndexedMesh& m, int k) {
    std::vector<Eigen::Vector3d> out;
    for (const auto& t : all_triangles(m)) {
        const auto& a = m.points_world[t[0]];
        const auto& b = m.points_world[t[1]];
        const auto& c = m.points_world[t[2]];
        for (int i = 0; i <= k; ++i)
            for (int j = 0; i + j <= k; ++j)
                out.push_back(a + (b - a) * (double(i) / k) +
                              (c - a) * (double(j) / k));
    }
    return out;
}

}  // namespace isoray::test
