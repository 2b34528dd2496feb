#pragma once
// A chunked mesher's meshes as one .glb: a node per chunk with surface,
// named chunk_X_Y_Z by its position in chunks, float32 positions as the
// engine computed them (bit-identical along seams) and the caller's normals.

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <vector>

#include "engine/region/chunked_mesher.h"

namespace examples {

void write_chunk_glb(const isoray::ChunkedMesher& mesher,
                     const std::function<Eigen::Vector3i(std::size_t)>& chunk_at,
                     const std::function<std::vector<Eigen::Vector3f>(std::size_t)>& normals,
                     const std::filesystem::path& path);

}  // namespace examples
