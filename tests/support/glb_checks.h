#pragma once
// A chunked .glb as a consumer reads it: tinygltf loads the file as
// written, and the chunks' vertices are welded by their float32 positions
// (the writer keeps seam vertices bit-identical, engine/io/write_gltf.h).

#include <tiny_gltf.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "engine/mesh/indexed_mesh.h"

namespace isoray::test {

struct WeldedGlb {
    IndexedMesh mesh;        // every node's triangles over the welded vertices
    std::size_t nodes = 0;
    std::vector<std::string> names;
};

// Loads `file`, checks every node's normals are unit vectors, one per
// vertex, and welds the nodes by position.
inline WeldedGlb weld_glb(const std::filesystem::path& file) {
    tinygltf::Model m;
    tinygltf::TinyGLTF loader;
    std::string err, warn;
    EXPECT_TRUE(loader.LoadBinaryFromFile(&m, &err, &warn, file.string())) << err;
    WeldedGlb out;
    out.nodes = m.nodes.size();
    std::map<std::array<float, 3>, std::uint32_t> index;
    const auto data = [&](int accessor) {
        const auto& a = m.accessors[std::size_t(accessor)];
        const auto& v = m.bufferViews[std::size_t(a.bufferView)];
        return m.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
    };
    for (const auto& node : m.nodes) {
        out.names.push_back(node.name);
        const auto& prim = m.meshes[std::size_t(node.mesh)].primitives.at(0);
        const int pos = prim.attributes.at("POSITION");
        const std::size_t n = m.accessors[std::size_t(pos)].count;
        std::vector<std::uint32_t> local(n);
        for (std::size_t i = 0; i < n; ++i) {
            std::array<float, 3> p{};
            std::memcpy(p.data(), data(pos) + 12 * i, 12);
            const auto [it, fresh] =
                index.try_emplace(p, std::uint32_t(out.mesh.points_world.size()));
            if (fresh) out.mesh.points_world.emplace_back(p[0], p[1], p[2]);
            local[i] = it->second;
        }
        const int nor = prim.attributes.at("NORMAL");
        EXPECT_EQ(m.accessors[std::size_t(nor)].count, n);
        for (std::size_t i = 0; i < n && i < m.accessors[std::size_t(nor)].count; ++i) {
            std::array<float, 3> v{};
            std::memcpy(v.data(), data(nor) + 12 * i, 12);
            EXPECT_NEAR(std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]), 1.0, 1e-5);
        }
        const auto& ia = m.accessors[std::size_t(prim.indices)];
        std::vector<std::uint32_t> idx(ia.count);
        std::memcpy(idx.data(), data(prim.indices), 4 * ia.count);
        for (std::size_t f = 0; f + 2 < idx.size(); f += 3)
            out.mesh.triangles.push_back({local[idx[f]], local[idx[f + 1]], local[idx[f + 2]]});
    }
    return out;
}

}  // namespace isoray::test
