#include "engine/mesh/split_quads.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "engine/detail/huge_pages.h"

namespace isoray {

namespace {

// cos of the angle between u and sign·v (lengths nu, nv > 0).
double cosine(const Eigen::Vector3d& u, double nu, const Eigen::Vector3d& v,
              double nv, double sign) {
    return std::clamp(sign * u.dot(v) / (nu * nv), -1.0, 1.0);
}

// Which edge of triangle pqr is shortest: 0 = pq, 1 = qr, 2 = rp (the first
// on a tie). The smallest angle of a triangle faces its shortest edge, so
// that angle alone scores the triangle: one cosine instead of three.
int shortest_edge(double npq, double nqr, double nrp) {
    if (npq <= nqr && npq <= nrp) return 0;
    return nqr <= nrp ? 1 : 2;
}

}  // namespace

double max_angle_cosine(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, bc = c - b, ca = a - c;
    const double nab = ab.norm(), nbc = bc.norm(), nca = ca.norm();
    switch (shortest_edge(nab, nbc, nca)) {
        case 0:  // the angle at c, between c→a and c→b
            return nab == 0 ? 1.0 : cosine(ca, nca, bc, nbc, -1);
        case 1:  // at a, between a→b and a→c
            return nbc == 0 ? 1.0 : cosine(ab, nab, ca, nca, -1);
        default:  // at b, between b→c and b→a
            return nca == 0 ? 1.0 : cosine(bc, nbc, ab, nab, -1);
    }
}

bool splits_along_ac(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     const Eigen::Vector3d& c, const Eigen::Vector3d& d) {
    // The six edges once; each triangle's score is max_angle_cosine's, bit
    // for bit: the same shortest edge (same lengths, same tie order) and
    // the same dot product (its vectors are these edges or their
    // negations, and negation is exact).
    const Eigen::Vector3d ab = b - a, bc = c - b, cd = d - c, ad = d - a,
                          ac = c - a, bd = d - b;
    const double nab = ab.norm(), nbc = bc.norm(), ncd = cd.norm(),
                 nad = ad.norm(), nac = ac.norm(), nbd = bd.norm();
    // Triangle pqr from pq = q − p, qr = r − q, pr = r − p and their
    // lengths: the cosine at the vertex facing the shortest edge.
    const auto score = [](const Eigen::Vector3d& pq, double npq,
                          const Eigen::Vector3d& qr, double nqr,
                          const Eigen::Vector3d& pr, double npr) {
        switch (shortest_edge(npq, nqr, npr)) {
            case 0:
                return npq == 0 ? 1.0 : cosine(pr, npr, qr, nqr, 1);
            case 1:
                return nqr == 0 ? 1.0 : cosine(pq, npq, pr, npr, 1);
            default:
                return npr == 0 ? 1.0 : cosine(qr, nqr, pq, npq, -1);
        }
    };
    const double abc = score(ab, nab, bc, nbc, ac, nac);
    const double acd = score(ac, nac, cd, ncd, ad, nad);
    const double bcd = score(bc, nbc, cd, ncd, bd, nbd);
    // b → d → a: edges bd, d→a = −ad, a→b; stored b→a is −ab.
    const double bda = score(bd, nbd, -ad, nad, -ab, nab);
    return std::max(abc, acd) <= std::max(bcd, bda);
}

void append_split_quads(std::span<const Eigen::Vector3d> points,
                        std::span<const std::array<std::uint32_t, 4>> quads,
                        std::vector<std::array<std::uint32_t, 3>>& triangles,
                        ExecutionPolicy policy) {
    // Quads handed to one task: six norms and twelve dots per quad.
    constexpr std::size_t kGrain = 4096;
    const std::size_t first = triangles.size();
    detail::resize_on_huge_pages(triangles, first + 2 * quads.size());
    const auto& P = points;
    parallel_for(policy, quads.size(), kGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t q = b; q < e; ++q) {
            const auto& v = quads[q];
            const bool use02 =
                splits_along_ac(P[v[0]], P[v[1]], P[v[2]], P[v[3]]);
            auto& t0 = triangles[first + 2 * q];
            auto& t1 = triangles[first + 2 * q + 1];
            if (use02) {
                t0 = {v[0], v[1], v[2]};
                t1 = {v[0], v[2], v[3]};
            } else {
                t0 = {v[1], v[2], v[3]};
                t1 = {v[1], v[3], v[0]};
            }
        }
    });
}

void split_quads(IndexedMesh& mesh, ExecutionPolicy policy) {
    append_split_quads(mesh.points_world, mesh.quads, mesh.triangles, policy);
    // Move-assigning an empty vector frees the quads (clear() keeps them).
    mesh.quads = std::vector<std::array<std::uint32_t, 4>>();
}

}  // namespace isoray
