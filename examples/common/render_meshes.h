#pragma once
// Pictures of meshes rendered by Mesa's off-screen OpenGL (OSMesa: no
// display, no GPU), smooth-shaded with the caller's normals and colours,
// written as PNG (stb_image_write).

#include <Eigen/Core>
#include <filesystem>
#include <span>
#include <vector>

#include "engine/mesh/indexed_mesh.h"

namespace examples {

struct ShadedMesh {
    const isoray::IndexedMesh* mesh = nullptr;
    std::vector<Eigen::Vector3f> normals;  // one unit normal per vertex
    std::vector<Eigen::Vector3f> colours;  // one RGB in [0, 1] per vertex
};

struct View {
    Eigen::Vector3d eye = Eigen::Vector3d(0, 0, 1);
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
    double fovy = 0.6;           // radians
    double near = 0.1, far = 1e4;  // world units along the view
    Eigen::Vector3f light = Eigen::Vector3f(-0.5f, 0.6f, 0.8f);  // towards it, world frame
    int width = 1280;
    int height = 800;
};

// Throws isoray::IoError if OSMesa cannot make a context or the file
// cannot be written (no file is left then), InvalidInput if a mesh's
// normals or colours do not match its vertices.
void render_png(std::span<const ShadedMesh> meshes, const View& view,
                const std::filesystem::path& path);

}  // namespace examples
