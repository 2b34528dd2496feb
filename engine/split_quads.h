#pragma once
//! \file
//! \brief Stage shared by the dual meshers: quads → triangles.
//!
//! Each quad (a, b, c, d) becomes two triangles along the diagonal whose
//! triangles have the larger smallest angle; a tie keeps the a–c diagonal.
//! The triangles of quad q are appended after the mesh's existing
//! triangles, at 2q and 2q + 1, so the result depends only on the mesh
//! (the same for every thread count) and a mesh that is "the same quads"
//! is "the same triangles".

#include <Eigen/Core>

#include "engine/indexed_mesh.h"
#include "octree/parallel.h"

namespace isoray {

//! Smallest interior angle of triangle abc, radians (0 if degenerate).
double min_angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& c);

//! Replaces every quad of `mesh` by two triangles (see the file comment).
void split_quads(IndexedMesh& mesh,
                 ExecutionPolicy policy = ExecutionPolicy::Parallel);

}  // namespace isoray
