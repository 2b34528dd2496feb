#pragma once
//! \file
//! \brief Octree construction, bottom-up: merging of sibling leaves into their parent
//! while a predicate allows it.
//!
//! Level by level from the finest up, a parent cell whose children inside
//! the data box (all of its children, or fewer next to the padding) are all
//! leaves is merged into one leaf when `can_merge(parent)` is true and
//! parent.level ≥ min_level. Merged parents can merge again at the next
//! level up, so one pass per level reaches the fixed point.
//!
//! Each pass marks merge groups (every index independent), then assembles
//! the new leaf array by count → exclusive scan → fill, so the result is the
//! same for every thread count.

#include <cstddef>
#include <functional>

#include "octree/cell_key.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray::octree {

//! Merge decision for a parent whose children are all leaves; must be safe
//! to call concurrently.
using CanMerge = std::function<bool(const CellKey& parent)>;

struct CoarsenParams {
    int min_level = 0;  //!< parents above this level are never formed
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

struct CoarsenStats {
    std::size_t leaves_before = 0;
    std::size_t leaves_after = 0;
    std::size_t predicate_calls = 0;  //!< candidate parents examined
    std::size_t merges = 0;           //!< parents formed
};

struct CoarsenResult {
    Octree tree;
    CoarsenStats stats;
};

//! \brief Merges sibling leaves of `tree` bottom-up while `can_merge`.
CoarsenResult coarsen(const Octree& tree, const CanMerge& can_merge,
                      const CoarsenParams& params = {});

}  // namespace isoray::octree
