#include "octree/octree.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "octree/validate.h"

namespace isoray::octree {

RootBox make_root_box(const IndexXyz& dims_finest) {
    std::uint32_t largest = 0;
    for (std::uint32_t n : dims_finest) {
        if (n == 0 || n > (std::uint32_t{1} << kMaxDepth))
            throw std::invalid_argument(
                "make_root_box: every dimension must be in [1, 2^21], got " +
                std::to_string(n));
        largest = std::max(largest, n);
    }
    int depth = 0;
    while ((std::uint32_t{1} << depth) < largest) ++depth;
    return {dims_finest, depth};
}

std::uint64_t IndexBox::volume() const {
    std::uint64_t v = 1;
    for (int axis = 0; axis < 3; ++axis)
        v *= max[axis] > min[axis] ? max[axis] - min[axis] : 0;
    return v;
}

bool IndexBox::empty() const { return volume() == 0; }

IndexBox box_finest(const CellKey& key, int depth) {
    const IndexXyz lo = min_corner_finest(key, depth);
    const std::uint32_t s = size_finest(key, depth);
    return {lo, {lo[0] + s, lo[1] + s, lo[2] + s}};
}

IndexBox clip_to_data(const CellKey& key, const RootBox& box) {
    IndexBox b = box_finest(key, box.depth);
    for (int axis = 0; axis < 3; ++axis) {
        b.max[axis] = std::min(b.max[axis], box.dims_finest[axis]);
        b.min[axis] = std::min(b.min[axis], b.max[axis]);
    }
    return b;
}

bool intersects_data(const CellKey& key, const RootBox& box) {
    const IndexXyz lo = min_corner_finest(key, box.depth);
    return lo[0] < box.dims_finest[0] && lo[1] < box.dims_finest[1] &&
           lo[2] < box.dims_finest[2];
}

bool inside_data(const CellKey& key, const RootBox& box) {
    const IndexBox b = box_finest(key, box.depth);
    return b.max[0] <= box.dims_finest[0] && b.max[1] <= box.dims_finest[1] &&
           b.max[2] <= box.dims_finest[2];
}

Octree::Octree(Trusted, const RootBox& box, std::vector<CellKey> sorted_leaves)
    : box_(box), leaves_(std::move(sorted_leaves)) {
    codes_.reserve(leaves_.size());
    for (const CellKey& k : leaves_) codes_.push_back(finest_code(k, depth()));
}

Octree Octree::from_leaves(const RootBox& box, std::vector<CellKey> leaves) {
    // Sort first so that the checker's "sorted" clause tests uniqueness only.
    for (const CellKey& k : leaves)
        if (k.level > box.depth)
            throw std::invalid_argument(
                "Octree::from_leaves: leaf level " + std::to_string(k.level) +
                " exceeds depth " + std::to_string(box.depth));
    std::sort(leaves.begin(), leaves.end(),
              [&](const CellKey& a, const CellKey& b) {
                  const std::uint64_t ca = finest_code(a, box.depth);
                  const std::uint64_t cb = finest_code(b, box.depth);
                  return ca != cb ? ca < cb : a.level < b.level;
              });
    const InvariantReport report = check_leaf_set(box, leaves);
    if (!report.is_valid)
        throw std::invalid_argument("Octree::from_leaves: " +
                                    report.first_violation);
    return Octree(Trusted{}, box, std::move(leaves));
}

std::optional<LeafId> Octree::find_leaf(const IndexXyz& ijk_finest) const {
    for (int axis = 0; axis < 3; ++axis)
        if (ijk_finest[axis] >= box_.dims_finest[axis]) return std::nullopt;
    const std::uint64_t code =
        morton_encode(ijk_finest[0], ijk_finest[1], ijk_finest[2]);
    // The holder is the last leaf whose range starts at or before `code`:
    // leaves tile the data box, so no later-starting leaf can hold it.
    const auto it = std::upper_bound(codes_.begin(), codes_.end(), code);
    return LeafId{static_cast<std::uint32_t>(it - codes_.begin() - 1)};
}

LeafRange Octree::leaves_in(const CellKey& key) const {
    return leaves_in(key, {0, static_cast<std::uint32_t>(leaves_.size())});
}

LeafRange Octree::leaves_in(const CellKey& key, LeafRange range) const {
    const std::uint64_t lo = finest_code(key, depth());
    const std::uint64_t hi = lo + finest_cell_count(key, depth());
    const auto first = codes_.begin() + range.begin;
    const auto last = codes_.begin() + range.end;
    auto b = std::lower_bound(first, last, lo);
    // A leaf that starts before `key` may still contain it.
    if (b != first) {
        const auto prev = b - 1;
        const std::size_t i = static_cast<std::size_t>(prev - codes_.begin());
        if (contains(leaves_[i], key))
            return {static_cast<std::uint32_t>(i),
                    static_cast<std::uint32_t>(i + 1)};
    }
    const auto e = std::lower_bound(b, last, hi);
    return {static_cast<std::uint32_t>(b - codes_.begin()),
            static_cast<std::uint32_t>(e - codes_.begin())};
}

std::vector<std::size_t> Octree::leaves_per_level() const {
    std::vector<std::size_t> count(static_cast<std::size_t>(depth()) + 1, 0);
    for (const CellKey& k : leaves_) ++count[k.level];
    return count;
}

}  // namespace isoray::octree
