#include "engine/quality/detail/scoring.h"

namespace isoray::detail {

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


}  // namespace isoray::detail
