#pragma once
//! \file
//! \brief Octree construction, top-down: refinement of the root (or of chosen leaves of
//! a tree) while a predicate says so.
//!
//! Starting from the root, a cell is split into its (up to 8) children that
//! intersect the data box while `should_split(key)` is true and
//! key.level < max_level; the rest become leaves. Children outside the data
//! box are virtual padding and are never created (see `octree/octree.h`).
//!
//! Runs breadth-first, one level at a time, each level in parallel by count
//! → exclusive scan → fill; leaves are then placed in Morton order through
//! per-cell subtree leaf counts (a bottom-up count and a top-down scan). The
//! result is identical for every thread count and `ExecutionPolicy`.

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include "octree/cell_key.h"
#include "octree/octree.h"
#include "octree/parallel.h"

namespace isoray::octree {

//! Split decision for one cell; must be safe to call concurrently. See
//! `octree/split_predicates.h` for the named ones.
using ShouldSplit = std::function<bool(const CellKey&)>;

struct SubdivideParams {
    IndexXyz dims_finest{1, 1, 1};  //!< data box in finest cells
    //! Deepest level created; clamped to the depth implied by dims_finest.
    int max_level = kMaxDepth;
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
};

struct SubdivideStats {
    std::size_t cells_visited = 0;    //!< cells created, root included
    std::size_t predicate_calls = 0;  //!< cells with level < max_level
    std::size_t cells_split = 0;      //!< internal cells
    std::size_t leaf_count = 0;
    std::vector<std::size_t> leaves_per_level;  //!< index 0 … depth
};

struct SubdivideResult {
    Octree tree;
    SubdivideStats stats;
};

//! \brief Builds the octree of `params.dims_finest` refined by
//! `should_split`.
//! \throw std::invalid_argument for a zero or too large dimension
//! (`make_root_box`) or a negative max_level.
SubdivideResult subdivide(const SubdivideParams& params,
                          const ShouldSplit& should_split);

//! \brief `tree` with the leaves `split` split and their children refined
//! by `should_split` as in `subdivide`: when `tree` came from `subdivide`
//! with a predicate P, the tree `subdivide` would build with "P, or the
//! cell contains a key of `split`", without asking P again about the cells
//! of `tree` (for callers that split a few leaves of a tree whose
//! predicate calls were expensive). Keys of `split` at max_level or deeper
//! stay leaves; repeats are allowed. `params.dims_finest` is not read (the
//! box is `tree`'s). Stats count the refinement's own cells: those split
//! are the leaves of `split` that were split and the new internal cells;
//! leaf counts are the result's.
//! \throw std::invalid_argument if a key of `split` is not a leaf of `tree`
//! or max_level is negative.
SubdivideResult refine(const Octree& tree, std::span<const CellKey> split,
                       const SubdivideParams& params,
                       const ShouldSplit& should_split);

}  // namespace isoray::octree
