#pragma once
//! \file
//! \brief `CellKey`: the address of one octree cell, and the index-space
//! arithmetic on it.
//!
//! Conventions used everywhere in `octree/`:
//! * **Levels.** Level 0 is the root cube. Level `L` cells are the root cut
//!   into 2^L cells per axis. The tree's `depth` D is its *finest* level: a
//!   level-D cell is one finest cell ("unit cell").
//! * **ijk.** `CellKey::ijk` counts cells *at the key's own level*, so it lies
//!   in [0, 2^level) per axis. The same cell in **finest index space** (units
//!   of finest cells, origin at the root's min corner) spans
//!   [ijk·s, ijk·s + s) per axis with s = 2^(D − level) (`size_finest`).
//! * **Child / corner numbering.** Child k (and corner k) of a cell has offset
//!   (k & 1, (k >> 1) & 1, (k >> 2) & 1) in (x, y, z). This is the bit order of
//!   `morton_encode`, so child k's Morton code is parent·8 + k. (The engine's
//!   Marching Cubes corner labelling in `engine/cell/cube.h` is a different,
//!   cyclic order; `octree/` never uses it.)
//! * **Edges.** The 12 edges of a cell are numbered 4·axis + ob + 2·oc, where
//!   the edge runs along `axis` and sits at offset ob on axis (axis+1)%3 and
//!   oc on axis (axis+2)%3 (offsets in {0, 1}).
//! * **Faces.** Face 2·axis + side is perpendicular to `axis`, on the low
//!   (side 0) or high (side 1) end.

#include <array>
#include <cstdint>

#include "octree/morton.h"

namespace isoray::octree {

//! Deepest supported finest level: Morton codes hold 21 bits per axis.
inline constexpr int kMaxDepth = 21;

//! Index-space position in finest cells (or of finest grid points).
using IndexXyz = std::array<std::uint32_t, 3>;

//! \brief Address of one cell: its level and its index at that level.
//! \see the file comment for the level / ijk conventions.
struct CellKey {
    std::uint8_t level = 0;
    IndexXyz ijk{0, 0, 0};

    friend constexpr bool operator==(const CellKey&, const CellKey&) = default;

    //! \pre level > 0.
    constexpr CellKey parent() const {
        return {static_cast<std::uint8_t>(level - 1),
                {ijk[0] >> 1, ijk[1] >> 1, ijk[2] >> 1}};
    }

    //! Child k ∈ [0, 8), numbered like corners (x bit 0, y bit 1, z bit 2).
    constexpr CellKey child(int k) const {
        const auto bit = [k](int axis) {
            return static_cast<std::uint32_t>((k >> axis) & 1);
        };
        return {
            static_cast<std::uint8_t>(level + 1),
            {2 * ijk[0] + bit(0), 2 * ijk[1] + bit(1), 2 * ijk[2] + bit(2)}};
    }

    //! Which child of its parent this cell is. \pre level > 0.
    constexpr int child_index() const {
        return static_cast<int>((ijk[0] & 1) | (ijk[1] & 1) << 1 |
                                (ijk[2] & 1) << 2);
    }

    //! The ancestor at level `l`. \pre l ≤ level.
    constexpr CellKey ancestor(int l) const {
        const int shift = level - l;
        return {static_cast<std::uint8_t>(l),
                {ijk[0] >> shift, ijk[1] >> shift, ijk[2] >> shift}};
    }

    //! Morton code of ijk at the key's own level (not comparable across
    //! levels; use `finest_code` for that).
    constexpr std::uint64_t morton() const {
        return morton_encode(ijk[0], ijk[1], ijk[2]);
    }
};

//! True iff cell `a` contains cell `b` (a cell contains itself).
constexpr bool contains(const CellKey& a, const CellKey& b) {
    return a.level <= b.level && b.ancestor(a.level) == a;
}

//! Edge length of `key` in finest cells, for a tree of depth `depth`.
//! \pre key.level ≤ depth.
constexpr std::uint32_t size_finest(const CellKey& key, int depth) {
    return std::uint32_t{1} << (depth - key.level);
}

//! Min corner of `key` in finest index space.
constexpr IndexXyz min_corner_finest(const CellKey& key, int depth) {
    const int shift = depth - key.level;
    return {key.ijk[0] << shift, key.ijk[1] << shift, key.ijk[2] << shift};
}

//! Corner c (numbered like children) of `key`, as a finest grid point.
constexpr IndexXyz corner_finest(const CellKey& key, int depth, int c) {
    const std::uint32_t s = size_finest(key, depth);
    IndexXyz p = min_corner_finest(key, depth);
    for (int axis = 0; axis < 3; ++axis)
        if ((c >> axis) & 1) p[axis] += s;
    return p;
}

//! Morton code of the key's min corner at finest resolution. Cells that do
//! not overlap have distinct codes, and the finest cells inside `key` have
//! exactly the codes [finest_code, finest_code + 8^(depth − level)).
constexpr std::uint64_t finest_code(const CellKey& key, int depth) {
    return key.morton() << (3 * (depth - key.level));
}

//! Number of finest cells inside `key` (8^(depth − level)).
constexpr std::uint64_t finest_cell_count(const CellKey& key, int depth) {
    return std::uint64_t{1} << (3 * (depth - key.level));
}

//! The level-`depth` cell holding the finest cell at `ijk_finest`.
constexpr CellKey finest_cell(const IndexXyz& ijk_finest, int depth) {
    return {static_cast<std::uint8_t>(depth), ijk_finest};
}

}  // namespace isoray::octree
