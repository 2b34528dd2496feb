#pragma once
// Internal to the adaptive mesher: where its output puts a fine vertex
// (world units). A coarse leaf's vertex is at the leaf's point, every other
// fine vertex at its fine point; looked up rather than copied, since a copy
// would cost 24 bytes per fine vertex.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/adaptive/collapse_embedded.h"
#include "engine/adaptive/collapse_fine_faces.h"
#include "engine/adaptive/place_leaf_vertices.h"

namespace isoray::detail {

// Plain meshes: a coarse leaf's representative is at the leaf's point.
struct PlainVertexPosition {
    const OctreeGridSampler& grid;
    const std::vector<Eigen::Vector3d>& fine_points;
    const CollapseFineFacesResult& collapsed;
    const PlaceLeafVerticesResult& coarse;

    Eigen::Vector3d operator()(std::uint32_t x) const {
        const std::uint32_t l = collapsed.leaf_of[x];
        const std::uint32_t k = l == kNoLeaf ? kNotCoarse : coarse.coarse_of_leaf[l];
        if (k == kNotCoarse || coarse.leaves[k].representative != x)
            return fine_points[x];
        return grid.to_world(coarse.leaves[k].position_index);
    }
};

// Embedded meshes: a coarse leaf's vertex (the fine vertex
// collapse_embedded chose) is at the leaf's cone vertex.
struct EmbeddedVertexPosition {
    const OctreeGridSampler& grid;
    const std::vector<Eigen::Vector3d>& fine_points;  // the embedded fine mesh's
    const CollapseEmbeddedResult& collapsed;
    const PlaceLeafVerticesResult& coarse;

    Eigen::Vector3d operator()(std::uint32_t x) const {
        const std::uint32_t l = collapsed.leaf_of[x];
        if (l != kNoCollapseLeaf && collapsed.leaf_vertex[l] == x)
            return grid.to_world(coarse.leaves[coarse.coarse_of_leaf[l]].apex_index);
        return fine_points[x];
    }
};

}  // namespace isoray::detail
