#pragma once
//! \file
//! \brief Face and edge neighbours of a leaf across levels.
//!
//! Across a face (or edge) a leaf sees either one leaf at its own level or
//! coarser, or a set of finer leaves that touch the face (edge). Both cases
//! are returned as a list in Morton (LeafId) order, with the level
//! difference; an empty list means the face (edge) is on the boundary of the
//! leaves (virtual padding or outside the root). Face and edge numbering as
//! in `octree/cell_key.h`.

#include <vector>

#include "octree/octree.h"

namespace isoray::octree {

//! \brief A leaf next to another one.
struct Neighbour {
    LeafId leaf;
    int level_delta = 0;  //!< neighbour level − own level (> 0: finer)
    friend bool operator==(const Neighbour&, const Neighbour&) = default;
};

//! \brief The leaves across face `face` (2·axis + side) of `leaf` that share
//! a part of positive area with it. O(k log n) for k neighbours.
//! \pre face ∈ [0, 6).
std::vector<Neighbour> face_neighbours(const Octree& tree, LeafId leaf,
                                       int face);

//! \brief The leaves diagonally across edge `edge` (4·axis + ob + 2·oc) of
//! `leaf`, i.e. in the quadrant opposite the leaf around the edge line, that
//! share a part of positive length of that line. A coarser leaf that fills
//! the opposite quadrant *and* an adjacent one shares a face with `leaf` and
//! is reported by `face_neighbours` only. O(k log n).
//! \pre edge ∈ [0, 12).
std::vector<Neighbour> edge_neighbours(const Octree& tree, LeafId leaf,
                                       int edge);

}  // namespace isoray::octree
