#include "octree/validate.h"

#include <string>
#include <utility>

namespace isoray::octree {
namespace {

std::string describe(const CellKey& k) {
    return "(level " + std::to_string(k.level) + ", ijk " +
           std::to_string(k.ijk[0]) + " " + std::to_string(k.ijk[1]) + " " +
           std::to_string(k.ijk[2]) + ")";
}

InvariantReport fail(std::string what) { return {false, std::move(what)}; }

}  // namespace

InvariantReport check_leaf_set(const RootBox& box,
                               std::span<const CellKey> leaves) {
    const int depth = box.depth;
    std::uint64_t clipped_volume = 0;
    std::uint64_t previous_end = 0;
    for (std::size_t i = 0; i < leaves.size(); ++i) {
        const CellKey& k = leaves[i];
        // 1. level and ijk in range
        if (k.level > depth)
            return fail("leaf " + describe(k) + " below depth");
        for (std::uint32_t c : k.ijk)
            if (c >= (std::uint32_t{1} << k.level))
                return fail("leaf " + describe(k) + " outside the root");
        // 2. not padding
        if (!intersects_data(k, box))
            return fail("leaf " + describe(k) + " is virtual padding");
        // 3 + 4. sorted, disjoint Morton ranges
        const std::uint64_t begin = finest_code(k, depth);
        if (i > 0 && begin < previous_end)
            return fail("leaf " + describe(k) + " overlaps or precedes leaf " +
                        describe(leaves[i - 1]));
        previous_end = begin + finest_cell_count(k, depth);
        clipped_volume += clip_to_data(k, box).volume();
    }
    // 5. no gap
    const std::uint64_t want = std::uint64_t{box.dims_finest[0]} *
                               box.dims_finest[1] * box.dims_finest[2];
    if (clipped_volume != want)
        return fail("clipped leaf volume " + std::to_string(clipped_volume) +
                    " != data box volume " + std::to_string(want));
    return {};
}

InvariantReport check_invariants(const Octree& tree) {
    return check_leaf_set(tree.box(), tree.leaves());
}

}  // namespace isoray::octree
