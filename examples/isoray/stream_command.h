#pragma once
// `isoray mesh --max-memory SIZE`: a raw or NRRD (raw encoding) file meshed
// brick by brick from disk and written as it is made (engine/region/
// stream_mesh.h, engine/io/write_streamed_mesh.h), within a memory limit.

#include <optional>
#include <string>

#include "engine/region/stream_mesh.h"
#include "mesh_options.h"

namespace isoray::cli {

//! The streamed mesher's parameters for `o`'s mesh options at `iso`, bricks
//! of `brick` cells (shared with isoray-mpi).
inline StreamMeshParams stream_params(const MeshOptions& o, double iso, int brick) {
    StreamMeshParams p;
    const PlacementMode placement =
        o.placement == "diagonal" ? PlacementMode::Diagonal : PlacementMode::Projected;
    const FaceKind faces = o.faces == "quads" ? FaceKind::Quads : FaceKind::Triangles;
    if (o.adaptive) {
        AdaptiveRegionParams ap;
        ap.adaptive = {.isovalue = iso,
                       .tolerance = *o.adaptive,
                       .placement = placement,
                       .faces = faces,
                       .close_boundary = o.close_boundary,
                       .embedded = !o.allow_crossings};
        ap.brick = brick;
        p.mesh = ap;
    } else {
        p.mesh = DualContourParams{.isovalue = iso,
                                   .placement = placement,
                                   .faces = faces,
                                   .close_boundary = o.close_boundary,
                                   .embedded = !o.allow_crossings};
    }
    p.brick = brick;
    return p;
}

//! \throw UsageError, InvalidInput, IoError as `isoray mesh`.
int run_mesh_streamed(const MeshOptions& o);

}  // namespace isoray::cli
