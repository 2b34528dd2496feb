#include "engine/quality/detail/scoring.h"

namespace isoray::detail {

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


}  // namespace isoray::detail
