#include "engine/adaptive/adaptive_contour.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "engine/adaptive/detail/adaptive_rounds.h"
#include "engine/adaptive/collapse_embedded.h"
#include "engine/adaptive/collapse_fine_faces.h"
#include "engine/adaptive/detail/vertex_positions.h"
#include "engine/adaptive/find_leaves_to_split.h"
#include "engine/adaptive/fit_leaf_cone.h"
#include "engine/adaptive/index_fine_surface.h"
#include "engine/adaptive/place_leaf_vertices.h"
#include "engine/detail/cone_score.h"
#include "engine/detail/huge_pages.h"
#include "engine/detail/stopwatch.h"
#include "engine/detail/tie_depth.h"
#include "engine/exceptions.h"
#include "engine/mesh/compact_vertices.h"
#include "engine/mesh/split_quads.h"
#include "engine/uniform/detail/fine_mesh.h"

namespace isoray {
namespace {

using octree::CellKey;

// Octree builds: the first and the refinements for folded leaves; each
// splits every folded leaf, so the folds move to finer leaves (the finest
// level has none to fix).
constexpr int kMaxRounds = 8;

// Step 6: the output mesh of `tris` and `quads` (over n fine vertices): the
// vertices they use, in fine order, at position(v) in leaf(v); quads split
// in triangles mode.
template <class Position, class Leaf>
void assemble(std::vector<std::array<std::uint32_t, 3>>&& tris,
              std::vector<std::array<std::uint32_t, 4>>&& quads, std::size_t n,
              const Position& position, const Leaf& leaf,
              const AdaptiveContourParams& params, AdaptiveContourResult& out) {
    const std::vector<std::uint32_t> kept = compact_vertices(n, tris, quads);
    IndexedMesh& mesh = out.mesh;
    detail::reserve_on_huge_pages(mesh.points_world, kept.size());
    detail::reserve_on_huge_pages(out.vertex_leaf, kept.size());
    for (const std::uint32_t v : kept) {
        mesh.points_world.push_back(position(v));
        out.vertex_leaf.push_back(leaf(v));
    }
    mesh.triangles = std::move(tris);
    mesh.quads = std::move(quads);
    if (params.faces == FaceKind::Triangles) split_quads(mesh, params.policy);
    out.stats.vertices = mesh.points_world.size();
    out.stats.triangles = mesh.triangles.size();
    out.stats.quads = mesh.quads.size();
}

}  // namespace

namespace detail {

FineMeshes fine_meshes(const VolumeView& volume, const AdaptiveContourParams& params) {
    // The leaf rules and placement read the plain dual mesh (one vertex per
    // surface piece per cell, quads around cut edges); an embedded mesh is
    // the embedded fine mesh collapsed.
    DualContourParams dp;
    dp.isovalue = params.isovalue;
    dp.placement = params.placement;
    dp.faces = FaceKind::Quads;
    dp.close_boundary = params.close_boundary;
    dp.embedded = false;
    dp.policy = params.policy;
    FineMeshes out;
    out.fine = detail::dual_contour_with_cells(volume, dp);
    if (params.embedded) {
        DualContourParams ep = dp;
        ep.embedded = true;
        out.emb = detail::dual_contour_with_cells(volume, ep);
    }
    return out;
}

AdaptiveRounds adaptive_rounds(const VolumeView& volume, const AdaptiveContourParams& params,
                               const octree::IndexBox& coarsen_box,
                               std::optional<FineMeshes> given) {
    if (!(params.tolerance >= 0) || !std::isfinite(params.tolerance))
        throw InvalidInput("adaptive_contour: the tolerance must be a finite "
                           "number of voxels ≥ 0");
    if (params.max_leaf_cells < 0)
        throw InvalidInput("adaptive_contour: max_leaf_cells must be ≥ 0");
    AdaptiveContourStats st;
    using detail::Clock;
    auto t = Clock::now();

    // Step 1.
    FineMeshes meshes = given ? std::move(*given) : fine_meshes(volume, params);
    detail::FineMesh& fine = meshes.fine;
    detail::FineMesh& emb = meshes.emb;
    st.fine = params.embedded ? emb.stats : fine.stats;
    st.seconds.fine_mesh = detail::seconds_since(t);
    t = Clock::now();

    // Step 2, first part: the fine surface indexed by octree cell.
    FineSurface surface = index_fine_surface(
        volume, fine, params.isovalue, params.close_boundary);
    // The index holds its own copy, a third of the size.
    fine.vertex_cell = decltype(fine.vertex_cell)();
    const BuildOctreeParams bp{.isovalue = params.isovalue,
                               .tolerance = params.tolerance,
                               .close_boundary = params.close_boundary,
                               .policy = params.policy,
                               .max_leaf_cells = params.max_leaf_cells,
                               .coarsen_box = coarsen_box};
    const OctreeGridSampler grid(volume, surface.lo);
    // Embedded: how deep inside its leaf a coarse vertex must lie (cell
    // units) for its cone to stay off the leaf's faces once written as
    // float32.
    const double margin = detail::float32_tie_depth(
        volume, Eigen::Vector3d::Constant(double(surface.lo)),
        Eigen::Vector3d(double(surface.lo + long(surface.box.dims_finest[0])),
                        double(surface.lo + long(surface.box.dims_finest[1])),
                        double(surface.lo + long(surface.box.dims_finest[2]))));

    // Steps 2–5, round by round. The last round's faces: collapsed
    // (embedded) or plain.
    const LeafDistanceParams distance{.tolerance = params.tolerance,
                                      .isovalue = params.isovalue,
                                      .policy = params.policy};
    CollapseEmbeddedResult collapsed;
    CollapseFineFacesResult plain;
    std::optional<BuildOctreeResult> built;
    PlaceLeafVerticesResult coarse;  // the last round's leaves
    std::vector<CellKey> coarse_keys;  // and their keys
    std::vector<CellKey> to_split;
    for (int round = 0;; ++round) {
        // Later rounds split only the flagged leaves: the rules' answers
        // elsewhere cannot change, and a rebuild would cost as much as the
        // first build.
        if (round == 0)
            built.emplace(build_octree(volume, surface, fine.mesh, bp));
        else
            built.emplace(refine_octree(volume, surface, fine.mesh,
                                        std::move(*built), to_split, bp));
        st.octree = built->stats;
        st.seconds.build_octree += detail::seconds_since(t);
        t = Clock::now();
        const octree::Octree& tree = built->tree;

        // Step 3.
        coarse = place_leaf_vertices(
            grid, surface, fine.mesh, tree, std::move(coarse.leaves), coarse_keys,
            {.isovalue = params.isovalue, .placement = params.placement,
             .policy = params.policy});
        st.coarse_vertices = coarse.stats.coarse_vertices;
        st.diagonal_crossings = coarse.stats.diagonal_crossings;
        st.vertex_fallbacks = coarse.stats.vertex_fallbacks;
        st.projected_fallbacks = coarse.stats.projected_fallbacks;
        st.seconds.place += detail::seconds_since(t);
        t = Clock::now();

        // Steps 4 and 5.
        LeavesToSplit split;
        if (params.embedded) {
            std::vector<std::uint8_t> is_coarse(tree.leaf_count(), 0);
            for (const CoarseLeaf& c : coarse.leaves) is_coarse[c.leaf] = 1;
            collapsed = collapse_embedded(tree, emb.mesh, emb.vertex_cell,
                                          emb.vertex_edge, is_coarse,
                                          {params.policy});
            st.collapsed_faces = collapsed.stats.collapsed_faces;
            st.face_points = collapsed.stats.face_points;
            st.chord_splits = collapsed.stats.chord_splits;
            st.pinched_faces = 0;
            st.cone_refits = fit_leaf_cones(
                grid, tree, collapsed, emb.mesh, coarse.leaves,
                {.isovalue = params.isovalue,
                 .min_depth = std::max(detail::kConeMinDepth, 2.0 * margin),
                 .policy = params.policy});
            split = find_leaves_to_split(grid, surface, tree, coarse, collapsed,
                                         emb.mesh, margin, distance);
        } else {
            plain = collapse_fine_faces(surface, fine.mesh, tree, coarse,
                                        {params.policy}, std::move(plain));
            st.collapsed_faces = plain.stats.collapsed_faces;
            st.pinched_faces = plain.stats.pinched_faces;
            split = find_leaves_to_split(grid, surface, tree, coarse, plain,
                                         fine.mesh, distance);
        }
        // Unembedded cones and leaves too far from their surface are split
        // until none is left (the finest level has neither), folds up to
        // the round limit.
        const bool last_fold_round = round + 1 >= kMaxRounds;
        to_split.clear();
        coarse_keys.resize(coarse.leaves.size());
        std::size_t n_unembedded = 0, n_far = 0, n_folded = 0;
        for (std::size_t k = 0; k < coarse.leaves.size(); ++k) {
            coarse_keys[k] = tree.leaves()[coarse.leaves[k].leaf];
            const bool unembedded = split.unembedded[k];
            const bool far = !unembedded && split.too_far[k];
            n_unembedded += unembedded;
            n_far += far;
            n_folded += split.folded[k] && !unembedded && !far;
            if (unembedded || far || (split.folded[k] && !last_fold_round))
                to_split.push_back(coarse_keys[k]);
        }
        st.seconds.connect += detail::seconds_since(t);
        t = Clock::now();
        if (to_split.empty()) {
            st.folded_leaves = n_folded;
            st.rounds = round + 1;
            break;
        }
        st.refined_unembedded += n_unembedded;
        st.refined_too_far += n_far;
        if (!last_fold_round) st.refined_folds += n_folded;
    }

    // Only the fine points and the last round's leaves and faces are left
    // for the output: the index and the plain fine faces go here, before
    // it is assembled, where the peak would otherwise be
    // (docs/performance.md, "Memory"). (Move-assigning empties frees; `= {}`
    // would keep the capacity.)
    surface = FineSurface();
    fine.mesh.quads = decltype(fine.mesh.quads)();
    fine.mesh.triangles = decltype(fine.mesh.triangles)();
    return {std::move(fine), std::move(emb),          std::move(built->tree),
            grid,            std::move(coarse),       std::move(collapsed),
            std::move(plain), std::move(st)};
}

}  // namespace detail

AdaptiveContourResult adaptive_contour(const VolumeView& volume,
                                       const AdaptiveContourParams& params) {
    detail::AdaptiveRounds r = detail::adaptive_rounds(volume, params);
    auto t = detail::Clock::now();
    const OctreeGridSampler& grid = *r.grid;
    const int lo = grid.lo;
    // Step 6.
    AdaptiveContourResult out{{}, std::move(r.stats), std::move(r.tree), lo, {}};
    if (params.embedded) {
        const auto& cl = r.collapsed;
        assemble(
            std::move(r.collapsed.triangles), std::move(r.collapsed.quads),
            r.emb.mesh.points_world.size(),
            detail::EmbeddedVertexPosition{grid, r.emb.mesh.points_world, cl, r.coarse},
            [&](std::uint32_t v) {
                return cl.leaf_of[v] == kNoCollapseLeaf ? kNoLeaf : cl.leaf_of[v];
            },
            params, out);
    } else {
        const std::size_t nv = r.fine.mesh.points_world.size();
        assemble(
            std::move(r.plain.triangles), std::move(r.plain.quads), nv,
            detail::PlainVertexPosition{grid, r.fine.mesh.points_world, r.plain, r.coarse},
            [&](std::uint32_t v) { return r.plain.leaf_of[v]; }, params, out);
    }
    out.stats.seconds.connect += detail::seconds_since(t);
    return out;
}

}  // namespace isoray
