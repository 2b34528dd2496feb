#include "engine/adaptive/collapse_fine_faces.h"

#include "engine/adaptive/adaptive_contour.h"
#include "engine/detail/huge_pages.h"

namespace isoray {
namespace {

// Fine vertices handed to one task for the leaf look-up (a binary search).
constexpr std::size_t kVertexGrain = 8192;

}  // namespace

CollapseFineFacesResult collapse_fine_faces(
    const FineSurface& surface, const IndexedMesh& fine,
    const octree::Octree& tree, const PlaceLeafVerticesResult& coarse,
    const CollapseFineFacesParams& params, CollapseFineFacesResult&& reuse) {
    CollapseFineFacesResult r = std::move(reuse);
    const std::size_t nv = fine.points_world.size();
    // Per fine vertex and per fine face, advised for huge pages (see
    // huge_pages.h); a fine face gives at most one triangle or quad.
    if (r.leaf_of.size() != nv) {  // every entry is written below
        detail::assign_on_huge_pages(r.leaf_of, nv, kNoLeaf);
        detail::assign_on_huge_pages(r.rep, nv, 0u);
    }
    detail::reserve_on_huge_pages(r.triangles, fine.face_count());
    detail::reserve_on_huge_pages(r.quads, fine.quads.size());

    // Fine vertex → leaf → representative.
    parallel_for(params.policy, nv, kVertexGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t v = b; v < e; ++v) {
            r.rep[v] = std::uint32_t(v);
            r.leaf_of[v] = kNoLeaf;
            const std::uint32_t c = surface.vertex_cell[v];
            if (c == kNoFineCell) continue;
            const FineCell& cell = surface.cells[c];
            const auto leaf = tree.find_leaf({cell.x, cell.y, cell.z});
            r.leaf_of[v] = leaf->index;
            const std::uint32_t k = coarse.coarse_of_leaf[leaf->index];
            if (k != kNotCoarse) r.rep[v] = coarse.leaves[k].representative;
        }
    });

    r.triangles.clear();
    r.quads.clear();
    r.stats = {};
    const auto emit = [&](const std::uint32_t* f, int n) {
        std::uint32_t v[4];
        int k = 0;
        for (int i = 0; i < n; ++i) {
            const std::uint32_t x = r.rep[f[i]];
            if (k == 0 || v[k - 1] != x) v[k++] = x;
        }
        while (k > 1 && v[k - 1] == v[0]) --k;
        if (k < 3) {
            ++r.stats.collapsed_faces;
            return;
        }
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < i; ++j)
                if (v[i] == v[j]) {
                    ++r.stats.pinched_faces;
                    return;
                }
        if (k == 3) r.triangles.push_back({v[0], v[1], v[2]});
        else r.quads.push_back({v[0], v[1], v[2], v[3]});
    };
    for (const auto& f : fine.triangles) emit(f.data(), 3);
    for (const auto& f : fine.quads) emit(f.data(), 4);
    return r;
}

}  // namespace isoray
