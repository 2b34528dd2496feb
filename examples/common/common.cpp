#include <algorithm>
#include <cmath>

#include "chunk_glb.h"
#include "engine/io/write_gltf.h"
#include "progress.h"

namespace examples {

Percentiles percentiles(std::vector<double> values) {
    if (values.empty()) return {};
    std::sort(values.begin(), values.end());
    const auto rank = [&](double q) {
        const auto k = std::size_t(std::ceil(q * double(values.size())));
        return values[std::clamp<std::size_t>(k, 1, values.size()) - 1];
    };
    return {rank(0.5), rank(0.95), values.back()};
}

void write_chunk_glb(const isoray::ChunkedMesher& mesher,
                     const std::function<Eigen::Vector3i(std::size_t)>& chunk_at,
                     const std::function<std::vector<Eigen::Vector3f>(std::size_t)>& normals,
                     const std::filesystem::path& path) {
    std::vector<isoray::GltfNode> nodes;
    for (std::size_t b = 0; b < mesher.brick_count(); ++b) {
        const isoray::IndexedMesh& m = mesher.brick_mesh(b).mesh;
        if (m.face_count() == 0) continue;
        const Eigen::Vector3i at = chunk_at(b);
        isoray::GltfNode node;
        node.name = "chunk_" + std::to_string(at.x()) + "_" + std::to_string(at.y()) + "_" +
                    std::to_string(at.z());
        node.mesh = &m;
        node.normals = normals(b);
        nodes.push_back(std::move(node));
    }
    isoray::write_glb(nodes, path);
}

}  // namespace examples
