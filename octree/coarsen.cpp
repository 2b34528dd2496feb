#include "octree/coarsen.h"

#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace isoray::octree {
namespace {

// Leaves per task for the marking and filling loops: each item is a few
// comparisons, so chunks must be large to amortise scheduling.
constexpr std::size_t kLeafGrain = 4096;

struct Sibship {
    int first_child = 8;  // lowest child index inside the data box
    int count = 0;        // children inside the data box
};

Sibship present_children(const CellKey& parent, const RootBox& box) {
    Sibship s;
    for (int k = 7; k >= 0; --k)
        if (intersects_data(parent.child(k), box)) {
            s.first_child = k;
            ++s.count;
        }
    return s;
}

}  // namespace

CoarsenResult coarsen(const Octree& tree, const CanMerge& can_merge,
                      const CoarsenParams& params) {
    const RootBox& box = tree.box();
    const ExecutionPolicy policy = params.policy;
    std::vector<CellKey> cur(tree.leaves().begin(), tree.leaves().end());
    CoarsenStats stats;
    stats.leaves_before = cur.size();

    for (int level = box.depth; level > params.min_level && level > 0;
         --level) {
        const std::size_t n = cur.size();
        // 1. Mark merge groups: group_size[i] = m > 0 iff leaves i … i+m−1
        //    are all the present children of one parent and it may merge.
        //    (Siblings are contiguous in Morton order.)
        std::vector<std::uint8_t> group_size(n, 0);
        std::vector<std::uint8_t> asked(n, 0);
        parallel_for(policy, n, kLeafGrain, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const CellKey& k = cur[i];
                if (k.level != level) continue;
                const CellKey parent = k.parent();
                const Sibship sib = present_children(parent, box);
                if (k.child_index() != sib.first_child) continue;
                const std::size_t m = static_cast<std::size_t>(sib.count);
                if (i + m > n) continue;
                bool complete = true;
                for (std::size_t j = 1; j < m && complete; ++j)
                    complete = cur[i + j].level == level &&
                               cur[i + j].parent() == parent;
                if (!complete) continue;
                asked[i] = 1;
                if (can_merge(parent))
                    group_size[i] = static_cast<std::uint8_t>(m);
            }
        });
        // 2. Count output leaves per chunk: a merged group yields its parent
        //    at its first index and nothing at the others.
        std::vector<std::uint8_t> emits(n, 1);
        parallel_for(policy, n, kLeafGrain, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                for (std::size_t back = 1; back < 8 && back <= i; ++back)
                    if (group_size[i - back] > back) emits[i] = 0;
            }
        });
        const std::size_t n_chunks = (n + kLeafGrain - 1) / kLeafGrain;
        std::vector<std::size_t> offset(n_chunks, 0);
        parallel_for(policy, n_chunks, 1, [&](std::size_t b, std::size_t e) {
            for (std::size_t c = b; c < e; ++c) {
                const std::size_t hi = std::min(n, (c + 1) * kLeafGrain);
                for (std::size_t i = c * kLeafGrain; i < hi; ++i)
                    offset[c] += emits[i];
            }
        });
        const std::size_t total =
            exclusive_scan(std::span<std::size_t>(offset));
        // 3. Fill.
        std::vector<CellKey> next(total);
        parallel_for(policy, n_chunks, 1, [&](std::size_t b, std::size_t e) {
            for (std::size_t c = b; c < e; ++c) {
                std::size_t out = offset[c];
                const std::size_t hi = std::min(n, (c + 1) * kLeafGrain);
                for (std::size_t i = c * kLeafGrain; i < hi; ++i) {
                    if (!emits[i]) continue;
                    next[out++] = group_size[i] ? cur[i].parent() : cur[i];
                }
            }
        });
        for (std::size_t i = 0; i < n; ++i) {
            stats.predicate_calls += asked[i];
            stats.merges += group_size[i] != 0;
        }
        cur = std::move(next);
    }
    stats.leaves_after = cur.size();
    return {OctreeBuilder::wrap_sorted(box, std::move(cur)), stats};
}

}  // namespace isoray::octree
