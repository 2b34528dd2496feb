#include "engine/split_quads.h"

#include <algorithm>
#include <cmath>

namespace isoray {

double max_angle_cosine(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
    const auto cosine = [](const Eigen::Vector3d& p, const Eigen::Vector3d& q,
                           const Eigen::Vector3d& r) {
        const Eigen::Vector3d u = q - p, v = r - p;
        const double nu = u.norm(), nv = v.norm();
        if (nu == 0 || nv == 0) return 1.0;
        return std::clamp(u.dot(v) / (nu * nv), -1.0, 1.0);
    };
    return std::max({cosine(a, b, c), cosine(b, c, a), cosine(c, a, b)});
}

bool splits_along_ac(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    return std::max(max_angle_cosine(a, b, c), max_angle_cosine(a, c, d)) <=
           std::max(max_angle_cosine(b, c, d), max_angle_cosine(b, d, a));
}

void split_quads(IndexedMesh& mesh, ExecutionPolicy policy) {
    // Quads handed to one task: twelve cosines per quad, ~0.05 µs.
    constexpr std::size_t kGrain = 4096;
    const std::size_t first = mesh.triangles.size();
    mesh.triangles.resize(first + 2 * mesh.quads.size());
    const auto& P = mesh.points_world;
    parallel_for(policy, mesh.quads.size(), kGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t q = b; q < e; ++q) {
            const auto& v = mesh.quads[q];
            const bool use02 =
                splits_along_ac(P[v[0]], P[v[1]], P[v[2]], P[v[3]]);
            auto& t0 = mesh.triangles[first + 2 * q];
            auto& t1 = mesh.triangles[first + 2 * q + 1];
            if (use02) {
                t0 = {v[0], v[1], v[2]};
                t1 = {v[0], v[2], v[3]};
            } else {
                t0 = {v[1], v[2], v[3]};
                t1 = {v[1], v[3], v[0]};
            }
        }
    });
    mesh.quads.clear();
}

}  // namespace isoray
