#pragma once
//! \file
//! \brief Small named refinement predicates for `subdivide` (split while
//! true) — the octree's side of the contract; the engine adds its own
//! (topology, flatness) in `engine/refine_policy.h`. Any callable
//! `bool(const CellKey&)` that is safe to call concurrently will do.

#include "octree/cell_key.h"
#include "octree/octree.h"

namespace isoray::octree {

//! \brief Splits every cell above `level`: uniform refinement to `level`.
struct MaxLevel {
    int level = 0;
    bool operator()(const CellKey& key) const { return key.level < level; }
};

//! \brief Splits every cell holding the finest cell `ijk_finest`: refines
//! down to one finest cell there and leaves the rest as coarse as possible,
//! so leaves of every level from 1 to depth meet around that point.
struct ContainsFinestCell {
    IndexXyz ijk_finest{0, 0, 0};
    int depth = 0;  //!< the tree's depth (RootBox::depth)
    bool operator()(const CellKey& key) const {
        return contains(key, finest_cell(ijk_finest, depth));
    }
};

//! \brief Splits cells that stick out of the data box, so that every leaf
//! lies inside it (at the price of fine leaves along box faces that are not
//! aligned to coarse cells). Combine with other predicates by `||`.
struct CrossesDataBoundary {
    RootBox box;
    bool operator()(const CellKey& key) const { return !inside_data(key, box); }
};

}  // namespace isoray::octree
