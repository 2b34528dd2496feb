#include "octree/subdivide.h"

#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <utility>

namespace isoray::octree {
namespace {

// Cells per task: enough that task overhead stays small next to the
// cheapest predicates (a level test) while leaving enough tasks for the
// coarse levels (the costs are in docs/performance.md, "Small costs behind
// code choices").
constexpr std::size_t kCellGrain = 512;

// One breadth-first level. Children of cell i are the contiguous run
// [child_begin[i], child_begin[i] + child_count[i]) of the next level, in
// child order, so every level stays in Morton order.
struct Level {
    std::vector<CellKey> keys;
    std::vector<std::uint32_t> child_begin;  // counts, then scanned offsets
    std::vector<std::uint8_t> child_count;   // 0 ⇒ leaf
    std::vector<std::uint32_t> subtree_leaves;
    std::vector<std::uint32_t> first_leaf;
};

int children_in_data(const CellKey& key, const RootBox& box) {
    int n = 0;
    for (int k = 0; k < 8; ++k) n += intersects_data(key.child(k), box);
    return n;
}

// The subtrees grown from `start` (disjoint keys in Morton order, each
// asked `should_split` like any other cell) as one Morton-ordered leaf
// array, with the counts of cells visited, asked and split added to `stats`.
std::vector<CellKey> grow(const RootBox& box, int max_level,
                          ExecutionPolicy policy, std::vector<CellKey> start,
                          const ShouldSplit& should_split,
                          SubdivideStats& stats) {
    // 1. Top-down: decide splits one generation at a time; count, scan, fill
    //    children. A generation holds keys of one level when grown from the
    //    root, of several when grown from refined leaves.
    std::vector<Level> levels(1);
    levels[0].keys = std::move(start);
    for (std::size_t l = 0;; ++l) {
        Level& cur = levels[l];
        const std::size_t n = cur.keys.size();
        stats.cells_visited += n;
        cur.child_begin.assign(n, 0);
        cur.child_count.assign(n, 0);
        std::size_t asked = 0;
        for (const CellKey& key : cur.keys) asked += key.level < max_level;
        stats.predicate_calls += asked;
        if (asked == 0) break;
        parallel_for(policy, n, kCellGrain, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                if (cur.keys[i].level >= max_level) continue;
                if (!should_split(cur.keys[i])) continue;
                const int c = children_in_data(cur.keys[i], box);
                cur.child_count[i] = static_cast<std::uint8_t>(c);
                cur.child_begin[i] = static_cast<std::uint32_t>(c);
            }
        });
        const std::uint32_t total =
            exclusive_scan(std::span<std::uint32_t>(cur.child_begin));
        if (total == 0) break;
        Level next;
        next.keys.resize(total);
        parallel_for(policy, n, kCellGrain, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                if (cur.child_count[i] == 0) continue;
                std::uint32_t out = cur.child_begin[i];
                for (int k = 0; k < 8; ++k) {
                    const CellKey child = cur.keys[i].child(k);
                    if (intersects_data(child, box)) next.keys[out++] = child;
                }
            }
        });
        levels.push_back(std::move(next));
    }

    // 2. Bottom-up: leaves under each cell.
    for (std::size_t l = levels.size(); l-- > 0;) {
        Level& cur = levels[l];
        const std::size_t n = cur.keys.size();
        cur.subtree_leaves.assign(n, 1);
        if (l + 1 == levels.size()) continue;
        const Level& below = levels[l + 1];
        parallel_for(policy, n, kCellGrain, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                if (cur.child_count[i] == 0) continue;
                std::uint32_t sum = 0;
                for (std::uint32_t j = 0; j < cur.child_count[i]; ++j)
                    sum += below.subtree_leaves[cur.child_begin[i] + j];
                cur.subtree_leaves[i] = sum;
            }
        });
    }

    // 3. Top-down: first leaf slot of each cell (a scan over siblings, and
    //    over the start keys), and every leaf written straight into its
    //    Morton-order slot.
    levels[0].first_leaf = levels[0].subtree_leaves;
    const std::uint32_t total_leaves =
        exclusive_scan(std::span<std::uint32_t>(levels[0].first_leaf));
    std::vector<CellKey> leaves(total_leaves);
    for (std::size_t l = 0; l < levels.size(); ++l) {
        Level& cur = levels[l];
        Level* below = l + 1 < levels.size() ? &levels[l + 1] : nullptr;
        if (below) below->first_leaf.assign(below->keys.size(), 0);
        parallel_for(policy, cur.keys.size(), kCellGrain,
                     [&](std::size_t b, std::size_t e) {
                         for (std::size_t i = b; i < e; ++i) {
                             std::uint32_t slot = cur.first_leaf[i];
                             if (cur.child_count[i] == 0) {
                                 leaves[slot] = cur.keys[i];
                                 continue;
                             }
                             for (std::uint32_t j = 0; j < cur.child_count[i];
                                  ++j) {
                                 const std::uint32_t c = cur.child_begin[i] + j;
                                 below->first_leaf[c] = slot;
                                 slot += below->subtree_leaves[c];
                             }
                         }
                     });
    }
    for (const Level& lv : levels)
        for (std::uint8_t c : lv.child_count) stats.cells_split += c != 0;
    return leaves;
}

SubdivideResult finish(const RootBox& box, std::vector<CellKey> leaves,
                       SubdivideStats stats) {
    stats.leaf_count = leaves.size();
    Octree tree = OctreeBuilder::wrap_sorted(box, std::move(leaves));
    stats.leaves_per_level = tree.leaves_per_level();
    return {std::move(tree), std::move(stats)};
}

}  // namespace

SubdivideResult subdivide(const SubdivideParams& params,
                          const ShouldSplit& should_split) {
    if (params.max_level < 0)
        throw std::invalid_argument("subdivide: max_level must be ≥ 0");
    const RootBox box = make_root_box(params.dims_finest);
    SubdivideStats stats;
    std::vector<CellKey> leaves =
        grow(box, std::min(params.max_level, box.depth), params.policy,
             {CellKey{}}, should_split, stats);
    return finish(box, std::move(leaves), std::move(stats));
}

SubdivideResult refine(const Octree& tree, std::span<const CellKey> split,
                       const SubdivideParams& params,
                       const ShouldSplit& should_split) {
    if (params.max_level < 0)
        throw std::invalid_argument("refine: max_level must be ≥ 0");
    const RootBox& box = tree.box();
    const int max_level = std::min(params.max_level, box.depth);
    // The split leaves by index (the look-up that validates a key finds
    // it), in leaf order, once each.
    std::vector<std::size_t> at;
    at.reserve(split.size());
    for (const CellKey& key : split) {
        const LeafRange r =
            key.level <= box.depth ? tree.leaves_in(key) : LeafRange{};
        if (r.size() != 1 || !(tree.leaves()[r.begin] == key))
            throw std::invalid_argument("refine: a key to split is not a "
                                        "leaf of the tree");
        if (key.level < max_level) at.push_back(r.begin);
    }
    std::sort(at.begin(), at.end());
    at.erase(std::unique(at.begin(), at.end()), at.end());

    // Their children in the data box start the growth (Morton order, since
    // the leaves are).
    const auto leaves = tree.leaves();
    std::vector<CellKey> start;
    for (std::size_t i : at)
        for (int k = 0; k < 8; ++k) {
            const CellKey child = leaves[i].child(k);
            if (intersects_data(child, box)) start.push_back(child);
        }
    SubdivideStats stats;
    stats.cells_split = at.size();
    const std::vector<CellKey> grown =
        grow(box, max_level, params.policy, std::move(start), should_split,
             stats);
    // Each split leaf's subtree is a contiguous run of `grown` (its
    // children's subtrees in order), which takes the leaf's place.
    std::vector<CellKey> out;
    out.reserve(leaves.size() - at.size() + grown.size());
    std::size_t g = 0;
    for (std::size_t i = 0, j = 0; i < leaves.size(); ++i) {
        if (j < at.size() && at[j] == i) {
            const CellKey leaf = leaves[i];
            while (g < grown.size() && contains(leaf, grown[g]))
                out.push_back(grown[g++]);
            ++j;
        } else {
            out.push_back(leaves[i]);
        }
    }
    return finish(box, std::move(out), std::move(stats));
}

}  // namespace isoray::octree
