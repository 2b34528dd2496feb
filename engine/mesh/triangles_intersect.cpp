#include "engine/mesh/triangles_intersect.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

namespace isoray {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

Point to_cgal(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

bool triangles_intersect(const std::array<Eigen::Vector3d, 3>& a,
                         const std::array<Eigen::Vector3d, 3>& b,
                         const std::array<int, 3>& shared_a) {
    const Kernel::Triangle_3 A(to_cgal(a[0]), to_cgal(a[1]), to_cgal(a[2]));
    const Kernel::Triangle_3 B(to_cgal(b[0]), to_cgal(b[1]), to_cgal(b[2]));
    // CGAL's predicates below require proper triangles (a collinear one
    // fails coplanar_orientation's precondition in checked builds).
    if (A.is_degenerate() || B.is_degenerate()) return true;
    int shared = 0, ia = -1, ib = -1, ja = -1, jb = -1;
    for (int i = 0; i < 3; ++i) {
        const int j = shared_a[std::size_t(i)];
        if (j < 0) continue;
        if (shared == 0) ia = i, ib = j;
        else ja = i, jb = j;
        ++shared;
    }
    if (shared == 0) return CGAL::do_intersect(A, B);
    if (shared == 1) {
        const Kernel::Segment_3 oa(A.vertex(ia + 1), A.vertex(ia + 2));
        const Kernel::Segment_3 ob(B.vertex(ib + 1), B.vertex(ib + 2));
        return CGAL::do_intersect(oa, B) || CGAL::do_intersect(ob, A);
    }
    if (shared == 2) {
        // Edge (p, q) shared; c and d the opposite corners.
        const Point& p = A.vertex(ia);
        const Point& q = A.vertex(ja);
        const Point& c = A.vertex(3 - ia - ja);
        const Point& d = B.vertex(3 - ib - jb);
        return CGAL::orientation(p, q, c, d) == CGAL::COPLANAR &&
               CGAL::coplanar_orientation(p, q, c, d) == CGAL::POSITIVE;
    }
    return false;  // the same triangle
}

}  // namespace isoray
