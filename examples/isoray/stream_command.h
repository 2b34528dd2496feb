#pragma once
// `isoray mesh --max-memory SIZE`: a raw or NRRD (raw encoding) file meshed
// brick by brick from disk and written as it is made (engine/region/
// stream_mesh.h, engine/io/write_streamed_mesh.h), within a memory limit.

#include "mesh_options.h"

namespace isoray::cli {

//! \throw UsageError, InvalidInput, IoError as `isoray mesh`.
int run_mesh_streamed(const MeshOptions& o);

}  // namespace isoray::cli
