#include "octree/neighbours.h"

#include <array>
#include <cstdint>

namespace isoray::octree {
namespace {

// Child bits an axis must have to touch the query; −1 = free.
using BitConstraint = std::array<int, 3>;

// Collects the leaves of `cell` (whose leaves are `range`) in child order
// whose children satisfy `want` at every step down.
void collect(const Octree& tree, const CellKey& cell, LeafRange range,
             const BitConstraint& want, int own_level,
             std::vector<Neighbour>& out) {
    if (range.empty()) return;
    if (range.size() == 1 &&
        tree.leaf(LeafId{range.begin}).level <= cell.level) {
        const int level = tree.leaf(LeafId{range.begin}).level;
        out.push_back({LeafId{range.begin}, level - own_level});
        return;
    }
    for (int k = 0; k < 8; ++k) {
        bool ok = true;
        for (int a = 0; a < 3; ++a)
            ok = ok && (want[a] < 0 || ((k >> a) & 1) == want[a]);
        if (!ok) continue;
        const CellKey c = cell.child(k);
        collect(tree, c, tree.leaves_in(c, range), want, own_level, out);
    }
}

// The same-level cell at `offset` (each −1, 0 or +1) from `key`, if inside
// the root.
bool shifted(const CellKey& key, const std::array<int, 3>& offset,
             CellKey& out) {
    const std::int64_t n = std::int64_t{1} << key.level;
    out.level = key.level;
    for (int a = 0; a < 3; ++a) {
        const std::int64_t c = std::int64_t{key.ijk[a]} + offset[a];
        if (c < 0 || c >= n) return false;
        out.ijk[a] = static_cast<std::uint32_t>(c);
    }
    return true;
}

std::vector<Neighbour> across(const Octree& tree, LeafId leaf,
                              const std::array<int, 3>& offset) {
    const CellKey key = tree.leaf(leaf);
    std::vector<Neighbour> out;
    CellKey next;
    if (!shifted(key, offset, next)) return out;
    // Children of the neighbour touch us on the side facing back.
    BitConstraint want{-1, -1, -1};
    for (int a = 0; a < 3; ++a)
        if (offset[a] != 0) want[a] = offset[a] > 0 ? 0 : 1;
    collect(tree, next, tree.leaves_in(next), want, key.level, out);
    // A coarser leaf holding the diagonal cell may also hold a face-adjacent
    // one; then it shares a face with us, not just the edge, and is a face
    // neighbour only.
    if (out.size() == 1 && out[0].level_delta < 0) {
        const IndexBox mine = box_finest(key, tree.depth());
        const IndexBox theirs =
            box_finest(tree.leaf(out[0].leaf), tree.depth());
        for (int a = 0; a < 3; ++a) {
            if (offset[a] == 0) continue;
            const bool flush = offset[a] > 0 ? theirs.min[a] == mine.max[a]
                                             : theirs.max[a] == mine.min[a];
            if (!flush) out.clear();
        }
    }
    return out;
}

}  // namespace

std::vector<Neighbour> face_neighbours(const Octree& tree, LeafId leaf,
                                       int face) {
    std::array<int, 3> offset{0, 0, 0};
    offset[face / 2] = (face & 1) ? 1 : -1;
    return across(tree, leaf, offset);
}

std::vector<Neighbour> edge_neighbours(const Octree& tree, LeafId leaf,
                                       int edge) {
    const int a = edge / 4;
    std::array<int, 3> offset{0, 0, 0};
    offset[(a + 1) % 3] = (edge & 1) ? 1 : -1;
    offset[(a + 2) % 3] = (edge & 2) ? 1 : -1;
    return across(tree, leaf, offset);
}

}  // namespace isoray::octree
