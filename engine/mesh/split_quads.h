#pragma once
//! \file
//! \brief Stage shared by the dual meshers: quads → triangles.
//!
//! Each quad (a, b, c, d) becomes two triangles along the diagonal whose
//! triangles have the larger smallest angle (`splits_along_ac`); a tie
//! keeps the a–c diagonal.
//! The triangles of quad q are appended after the mesh's existing
//! triangles, at 2q and 2q + 1, so the result depends only on the mesh
//! (the same for every thread count) and a mesh that is "the same quads"
//! is "the same triangles".

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "engine/mesh/indexed_mesh.h"
#include "octree/parallel.h"

namespace isoray {

//! Cosine of the smallest interior angle of triangle abc (1 if degenerate):
//! the smallest angle, compared without an acos (cos falls as angle rises).
double max_angle_cosine(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c);

//! Whether quad abcd splits along a–c (triangles abc, acd) rather than b–d:
//! the diagonal whose triangles have the larger smallest angle, a–c on a tie.
bool splits_along_ac(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     const Eigen::Vector3d& c, const Eigen::Vector3d& d);

//! Replaces every quad of `mesh` by two triangles (see the file comment).
void split_quads(IndexedMesh& mesh,
                 ExecutionPolicy policy = ExecutionPolicy::Parallel);

//! Appends the two triangles of each of `quads` (vertices indexing
//! `points`) to `triangles`, as split_quads does; for a caller that keeps
//! the quads' buffer for reuse.
void append_split_quads(std::span<const Eigen::Vector3d> points,
                        std::span<const std::array<std::uint32_t, 4>> quads,
                        std::vector<std::array<std::uint32_t, 3>>& triangles,
                        ExecutionPolicy policy = ExecutionPolicy::Parallel);

}  // namespace isoray
