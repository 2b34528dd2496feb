#pragma once
//! \file
//! \brief The exact test of whether two faces of a mesh cross: the one
//! score_quality counts pairs with and the embedded mesher checks its tubes
//! with (CGAL's exact predicates on the double coordinates given).
//!
//! Two triangles that share no vertex cross if they touch at all. Two that
//! share one vertex cross if either's opposite side meets the other. Two
//! that share an edge cross if they are coplanar with their third corners
//! on the same side of it (a fold onto each other).

#include <Eigen/Core>
#include <array>

namespace isoray {

//! `shared_a[i]` is the corner of b that corner i of a is (the same
//! vertex), or -1. A degenerate triangle (three collinear corners) counts
//! as crossing: nothing can be certified of it (score_quality leaves such
//! faces out before asking).
bool triangles_intersect(const std::array<Eigen::Vector3d, 3>& a,
                         const std::array<Eigen::Vector3d, 3>& b,
                         const std::array<int, 3>& shared_a);

}  // namespace isoray
