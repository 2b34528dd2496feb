#include "engine/adaptive/build_octree.h"
#include "engine/adaptive/index_fine_surface.h"

#include <algorithm>
#include <vector>

#include "engine/adaptive/detail/split_rules.h"
#include "octree/subdivide.h"

namespace isoray {

using detail::Refiner;
using octree::CellKey;

namespace {

// The stats every build reports of its tree.
void count_leaves(const FineSurface& surface, BuildOctreeResult& r) {
    r.stats.leaves = r.tree.leaf_count();
    r.stats.leaves_per_level = r.tree.leaves_per_level();
    r.stats.coarse_surface_leaves = 0;
    for (const CellKey& leaf : r.tree.leaves())
        if (leaf.level < r.tree.depth()) {
            const auto [b, e] = surface.cells_in(leaf);
            r.stats.coarse_surface_leaves += b != e;
        }
}

}  // namespace

BuildOctreeResult build_octree(const VolumeView& volume,
                               const FineSurface& surface,
                               const IndexedMesh& fine_mesh,
                               const BuildOctreeParams& params) {
    Refiner refine(volume, surface, fine_mesh, params);
    octree::SubdivideParams sp;
    sp.dims_finest = surface.box.dims_finest;
    sp.policy = params.policy;
    auto sub = octree::subdivide(
        sp, [&refine](const CellKey& key) { return refine(key); });
    BuildOctreeResult r{std::move(sub.tree), {}};
    refine.report(r.stats);
    count_leaves(surface, r);
    return r;
}

BuildOctreeResult refine_octree(const VolumeView& volume,
                                const FineSurface& surface,
                                const IndexedMesh& fine_mesh,
                                BuildOctreeResult built,
                                std::span<const CellKey> split,
                                const BuildOctreeParams& params) {
    Refiner rules(volume, surface, fine_mesh, params);
    octree::SubdivideParams sp;
    sp.policy = params.policy;
    auto sub = octree::refine(built.tree, split, sp, [&rules](const CellKey& key) {
        return rules(key);
    });
    // The split leaves, once each: finest leaves stay (nothing to split).
    std::vector<CellKey> unique(split.begin(), split.end());
    const int depth = built.tree.depth();
    std::sort(unique.begin(), unique.end(), [depth](const CellKey& a,
                                                    const CellKey& b) {
        return octree::finest_code(a, depth) < octree::finest_code(b, depth);
    });
    unique.erase(std::unique(unique.begin(), unique.end()), unique.end());
    const auto split_leaves = std::size_t(std::count_if(
        unique.begin(), unique.end(),
        [depth](const CellKey& k) { return k.level < depth; }));
    BuildOctreeResult r{std::move(sub.tree), std::move(built.stats)};
    rules.report(r.stats);
    r.stats.forced += split_leaves;
    count_leaves(surface, r);
    return r;
}

}  // namespace isoray
