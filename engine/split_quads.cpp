#include "engine/split_quads.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/detail/huge_pages.h"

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
    // The six edges once (6 square roots instead of 24). Each angle is the
    // one max_angle_cosine computes, bit for bit: its vectors are these
    // edges or their negations, and negation is exact.
    const Eigen::Vector3d ab = b - a, bc = c - b, cd = d - c, ad = d - a,
                          ac = c - a, bd = d - b;
    const double nab = ab.norm(), nbc = bc.norm(), ncd = cd.norm(),
                 nad = ad.norm(), nac = ac.norm(), nbd = bd.norm();
    // cos of the angle between u and sign·v.
    const auto cosine = [](const Eigen::Vector3d& u, double nu,
                           const Eigen::Vector3d& v, double nv, double sign) {
        if (nu == 0 || nv == 0) return 1.0;
        return std::clamp(sign * u.dot(v) / (nu * nv), -1.0, 1.0);
    };
    const double abc = std::max({cosine(ab, nab, ac, nac, 1),
                                 cosine(bc, nbc, ab, nab, -1),
                                 cosine(ac, nac, bc, nbc, 1)});
    const double acd = std::max({cosine(ac, nac, ad, nad, 1),
                                 cosine(cd, ncd, ac, nac, -1),
                                 cosine(ad, nad, cd, ncd, 1)});
    const double bcd = std::max({cosine(bc, nbc, bd, nbd, 1),
                                 cosine(cd, ncd, bc, nbc, -1),
                                 cosine(bd, nbd, cd, ncd, 1)});
    const double bda = std::max({cosine(bd, nbd, ab, nab, -1),
                                 cosine(ad, nad, bd, nbd, 1),
                                 cosine(ab, nab, ad, nad, 1)});
    return std::max(abc, acd) <= std::max(bcd, bda);
}

void split_quads(IndexedMesh& mesh, ExecutionPolicy policy) {
    // Quads handed to one task: six norms and twelve dots per quad.
    constexpr std::size_t kGrain = 4096;
    const std::size_t first = mesh.triangles.size();
    detail::resize_on_huge_pages(mesh.triangles, first + 2 * mesh.quads.size());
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
    // Move-assigning an empty vector frees the quads (clear() keeps them).
    mesh.quads = std::vector<std::array<std::uint32_t, 4>>();
}

}  // namespace isoray
