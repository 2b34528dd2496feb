#pragma once
//! \file
//! \brief `Octree`: an immutable, linear (pointer-free) adaptive octree over a
//! box of finest cells whose sides need not be equal or powers of two.
//!
//! The tree stores its leaves only, as `CellKey`s in one array sorted by
//! `finest_code` (Morton order of their min corner at finest resolution).
//! Because the finest cells inside any cell form one contiguous range of
//! Morton codes, the leaves inside any cell are one contiguous range of that
//! array (`leaves_in`), and the leaf holding a finest cell is found by one
//! binary search (`find_leaf`). Internal cells are implicit.
//!
//! **Data box and virtual padding.** The data extent is [0, n_x) × [0, n_y) ×
//! [0, n_z) in finest cells (`RootBox::dims_finest`). The root cube has side
//! 2^depth, the smallest power of two ≥ max(n). Cells that do not intersect
//! the data box are *virtual padding*: they are not leaves and are not
//! stored. Every leaf intersects the data box; a leaf may stick out of it
//! (only the part inside, `clip_to_data`, carries data). The leaves clipped to
//! the data box tile it exactly: no overlap, no gap. See
//! `octree/validate.h`.
//!
//! Octrees are built by the stages `subdivide` and `coarsen`, or from an
//! explicit leaf list with `Octree::from_leaves` (which checks it).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "octree/cell_key.h"

namespace isoray::octree {

//! \brief The data extent, in finest cells, and the tree depth it implies.
struct RootBox {
    IndexXyz dims_finest{1, 1, 1};  //!< data box size n per axis, finest cells
    int depth = 0;                  //!< finest level; root side is 2^depth

    friend bool operator==(const RootBox&, const RootBox&) = default;

    //! Side of the root cube in finest cells.
    std::uint32_t root_size_finest() const { return std::uint32_t{1} << depth; }
};

//! \brief The root box for a data extent: depth = ⌈log2 max(n)⌉.
//! \throw std::invalid_argument if a dimension is 0 or above 2^kMaxDepth.
RootBox make_root_box(const IndexXyz& dims_finest);

//! \brief Strongly typed index of a leaf in `Octree::leaves()`.
struct LeafId {
    std::uint32_t index = 0;
    friend bool operator==(const LeafId&, const LeafId&) = default;
    friend auto operator<=>(const LeafId&, const LeafId&) = default;
};

//! \brief A contiguous range [begin, end) of leaf indices.
struct LeafRange {
    std::uint32_t begin = 0;
    std::uint32_t end = 0;
    std::uint32_t size() const { return end - begin; }
    bool empty() const { return begin == end; }
};

//! \brief Axis-aligned box [min, max) in finest index space.
struct IndexBox {
    IndexXyz min{0, 0, 0};
    IndexXyz max{0, 0, 0};
    friend bool operator==(const IndexBox&, const IndexBox&) = default;
    std::uint64_t volume() const;
    bool empty() const;
};

//! The cell `key` as a box in finest index space (may leave the data box).
IndexBox box_finest(const CellKey& key, int depth);

//! The part of `key` inside the data box (empty if it is padding).
IndexBox clip_to_data(const CellKey& key, const RootBox& box);

//! True iff `key` has a finest cell inside the data box.
bool intersects_data(const CellKey& key, const RootBox& box);

//! True iff every finest cell of `key` is inside the data box.
bool inside_data(const CellKey& key, const RootBox& box);

//! \brief Immutable linear octree; see the file comment.
class Octree {
   public:
    //! \brief Builds a tree from any list of leaves (sorted here).
    //! \throw std::invalid_argument if the leaves, clipped to the data box,
    //! do not tile it exactly (the message names the first violation).
    static Octree from_leaves(const RootBox& box, std::vector<CellKey> leaves);

    const RootBox& box() const { return box_; }
    int depth() const { return box_.depth; }

    std::size_t leaf_count() const { return leaves_.size(); }
    CellKey leaf(LeafId id) const { return leaves_[id.index]; }
    //! All leaves in Morton (`finest_code`) order; LeafId indexes this span.
    std::span<const CellKey> leaves() const { return leaves_; }

    //! \brief The leaf holding the finest cell `ijk_finest`, by binary search
    //! (O(log n)); nullopt outside the data box.
    std::optional<LeafId> find_leaf(const IndexXyz& ijk_finest) const;

    //! \brief The leaves inside `key`, or the single leaf that contains `key`
    //! if `key` is at or below a leaf; empty for virtual padding.
    //! \pre key.level ≤ depth().
    LeafRange leaves_in(const CellKey& key) const;

    //! Narrows `range` (a result of `leaves_in(key)` or a superset of it) to
    //! `key` by binary search within it.
    LeafRange leaves_in(const CellKey& key, LeafRange range) const;

    //! Leaf counts per level, index 0 … depth().
    std::vector<std::size_t> leaves_per_level() const;

   private:
    struct Trusted {};
    Octree(Trusted, const RootBox& box, std::vector<CellKey> sorted_leaves);

    // Stages that produce valid, sorted leaf arrays bypass the O(n) check.
    friend struct OctreeBuilder;

    RootBox box_;
    std::vector<CellKey> leaves_;       // sorted by finest_code
    std::vector<std::uint64_t> codes_;  // finest_code of each leaf
};

//! \brief Internal door for the build stages (`subdivide`, `coarsen`):
//! wraps an already-sorted, already-valid leaf array without re-checking.
struct OctreeBuilder {
    static Octree wrap_sorted(const RootBox& box,
                              std::vector<CellKey> sorted_leaves) {
        return Octree(Octree::Trusted{}, box, std::move(sorted_leaves));
    }
};

}  // namespace isoray::octree
