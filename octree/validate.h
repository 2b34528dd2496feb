#pragma once
//! \file
//! \brief Invariant checks on leaf sets and octrees (used by tests, by
//! `Octree::from_leaves`, and for debugging new build stages).

#include <span>
#include <string>

#include "octree/cell_key.h"
#include "octree/octree.h"

namespace isoray::octree {

//! \brief Outcome of an invariant check: `is_valid`, else the first
//! violation found, in words.
struct InvariantReport {
    bool is_valid = true;
    std::string first_violation;
};

//! \brief Checks that `leaves` is a valid leaf array for `box`:
//! 1. every level is ≤ box.depth and every ijk lies inside the root;
//! 2. every leaf intersects the data box (padding is never a leaf);
//! 3. leaves are strictly sorted by `finest_code`;
//! 4. consecutive leaves do not overlap (Morton ranges are disjoint);
//! 5. the clipped volumes sum to n_x·n_y·n_z, so (with 2–4) the leaves
//!    clipped to the data box tile it with no gap.
//! O(n).
InvariantReport check_leaf_set(const RootBox& box,
                               std::span<const CellKey> leaves);

//! \brief `check_leaf_set` on the tree's own leaves.
InvariantReport check_invariants(const Octree& tree);

}  // namespace isoray::octree
