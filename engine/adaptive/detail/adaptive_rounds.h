#pragma once
// Internal to the adaptive mesher: steps 1–5 of adaptive_contour.h — the
// fine meshes, then the rounds of octree builds, placements, collapses and
// splits — ending with the last round's leaves and faces. adaptive_contour
// assembles its output from them (step 6); region meshing takes a brick's
// leaves from a run over a copy of the brick with a halo kept finest.

#include <optional>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/adaptive/collapse_embedded.h"
#include "engine/adaptive/collapse_fine_faces.h"
#include "engine/adaptive/index_fine_surface.h"
#include "engine/adaptive/place_leaf_vertices.h"
#include "engine/uniform/detail/fine_mesh.h"
#include "octree/octree.h"

namespace isoray::detail {

struct AdaptiveRounds {
    FineMesh fine;  // plain: its points; its faces are released
    FineMesh emb;   // embedded meshes only
    octree::Octree tree;  // the last round's
    std::optional<OctreeGridSampler> grid;
    PlaceLeafVerticesResult coarse;  // the last round's coarse leaves
    CollapseEmbeddedResult collapsed;  // embedded meshes: the last round's faces
    CollapseFineFacesResult plain;     // plain meshes: the last round's faces
    AdaptiveContourStats stats;       // all but the output counts
};

// Step 1 of adaptive_contour: the fine meshes, a function of the samples
// and the mesh options alone (not of the tolerance).
struct FineMeshes {
    FineMesh fine;  // plain
    FineMesh emb;   // embedded meshes only
};
FineMeshes fine_meshes(const VolumeView& volume, const AdaptiveContourParams& params);

// Steps 1–5 of adaptive_contour over `volume`; cells holding surface that
// are not inside `coarsen_box` (octree index space; empty: none) stay finest.
// `given`: step 1's result for this volume and these options, instead of
// computing it.
// \throw InvalidInput as adaptive_contour.
AdaptiveRounds adaptive_rounds(const VolumeView& volume, const AdaptiveContourParams& params,
                               const octree::IndexBox& coarsen_box = {},
                               std::optional<FineMeshes> given = std::nullopt);

}  // namespace isoray::detail
