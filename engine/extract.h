#pragma once
//! \file
//! \brief The one call from a volume to a mesh: `isoray::extract`.
//!
//! ```
//! auto r = isoray::extract(view, {.isovalue = 127.5});            // exact dual
//! auto a = isoray::extract(view, {.isovalue = 127.5,
//!                                 .method = isoray::Method::Adaptive,
//!                                 .tolerance = 0.5});             // octree
//! ```
//!
//! It runs one of the meshers with the shared options mapped onto its own
//! Params; the per-method calls (dual_contour, adaptive_contour,
//! marching_cubes) stay available and give the same meshes, bit for bit.
//! The pipeline the meshers share is numbered in docs/method.md.
//!
//! An isovalue the volume never crosses gives an empty mesh, not an error:
//! a region with no surface in it is normal (a chunk in the air).

#include <cstdint>
#include <functional>
#include <variant>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/region/mesh_region.h"
#include "engine/baselines/marching_cubes.h"
#include "engine/uniform/dual_contour.h"
#include "engine/mesh/indexed_mesh.h"
#include "engine/cell/place_points.h"
#include "engine/volume/volume.h"
#include "octree/parallel.h"

namespace isoray {

enum class Method : std::uint8_t {
    Dual,           //!< exact dual contouring on the uniform grid (dual_contour)
    Adaptive,       //!< on the adaptive octree (adaptive_contour)
    MarchingCubes,  //!< the baseline (marching_cubes): triangles, open box
};

struct ExtractParams {
    double isovalue = 0.0;  //!< field units; value ≥ iso is positive
    Method method = Method::Dual;
    //! Adaptive only: how far the mesh may stray from the finest surface
    //! (voxels, ≥ 0; 0 gives the uniform mesh).
    double tolerance = 0.5;
    PlacementMode placement = PlacementMode::Projected;  //!< Dual, Adaptive
    FaceKind faces = FaceKind::Triangles;                //!< Dual, Adaptive
    //! Dual, Adaptive: pad the volume virtually with its minimum, so every
    //! surface closes.
    bool close_boundary = false;
    //! Dual, Adaptive: no two faces cross (docs/self-intersections.md);
    //! false gives the plain dual mesh.
    bool embedded = true;
    ExecutionPolicy policy = ExecutionPolicy::Parallel;
    //! Worker threads for this call (0: as many as the process allows). The
    //! mesh is the same for any count.
    int threads = 0;
    //! Adaptive only: the largest side of a coarse leaf holding surface,
    //! finest cells (0: no limit); bounds how far apart a leaf's vertices
    //! and the samples deciding them are.
    int max_leaf_cells = 0;
    //! Adaptive only: mesh brick by brick (mesh_adaptive_region.h), bricks
    //! of this many cells per side — a power of two ≥ 8, the largest leaf
    //! then 8 — holding one brick's fine meshes at a time per thread
    //! instead of the whole grid's; 0: the whole grid at once.
    int brick = 0;
    //! With `brick`: called with the fraction of the work done (0..1), one
    //! call at a time.
    std::function<void(double)> progress{};
};

struct ExtractStats {
    Method method = Method::Dual;
    std::size_t vertices = 0;
    std::size_t triangles = 0;
    std::size_t quads = 0;
    //! The mesher's own counters.
    //! MeshRegionStats: the adaptive mesher by bricks.
    std::variant<DualContourStats, AdaptiveContourStats, MarchingCubesStats, MeshRegionStats>
        detail;
};

struct ExtractResult {
    IndexedMesh mesh;
    ExtractStats stats;
};

//! Reusable buffers for repeated extraction (an isovalue slider, animation
//! frames): see DualContourWorkspace. Used by Method::Dual; the other
//! methods allocate as usual.
class ExtractWorkspace {
public:
    //! Takes a finished result's mesh buffers for the next call to fill.
    void recycle(ExtractResult&& result);
    DualContourWorkspace& dual() { return dual_; }
    std::size_t capacity_bytes() const { return dual_.capacity_bytes(); }
    void release() { dual_.release(); }

private:
    DualContourWorkspace dual_;
};

//! Meshes the isosurface `value = params.isovalue` of `volume`.
//! \throw InvalidInput for parameters the method cannot honour: a negative
//! or non-finite tolerance for Adaptive; quads, close_boundary or
//! embedded = false asked of MarchingCubes (its triangles stay in their
//! cells, and it meshes the open box); a negative thread count.
ExtractResult extract(const VolumeView& volume, const ExtractParams& params = {});

//! As above, with the buffers of `workspace`.
ExtractResult extract(const VolumeView& volume, const ExtractParams& params,
                      ExtractWorkspace& workspace);

}  // namespace isoray
