#include "render.h"

#include <algorithm>

#include "render_meshes.h"

namespace sculpt {

void render_png(const SculptWorld& world, const std::vector<char>& edited,
                const std::filesystem::path& path, int width, int height) {
    const Eigen::Vector3d extent = (world.geometry().dims.cast<double>().array() - 1).matrix();
    const Eigen::Vector3d centre = extent / 2;
    const double size = extent.norm();
    examples::View view;
    view.eye = centre + Eigen::Vector3d(-0.45, -0.75, 0.5) * size;
    view.at = centre - Eigen::Vector3d(0, 0, 0.1 * extent.z());
    view.near = 0.05 * size;
    view.far = 4 * size;
    view.width = width;
    view.height = height;
    std::vector<examples::ShadedMesh> meshes;
    for (std::size_t b = 0; b < world.mesher().brick_count(); ++b) {
        const isoray::IndexedMesh& m = world.mesher().brick_mesh(b).mesh;
        if (m.face_count() == 0) continue;
        const Eigen::Vector3i at = world.chunk_at(b);
        const float shade = (at.x() + at.y() + at.z()) % 2 ? 0.92f : 1.0f;
        const bool warm = b < edited.size() && edited[b];
        examples::ShadedMesh s{&m, world.normals(b), {}};
        for (const Eigen::Vector3d& p : m.points_world) {
            const float t = float(std::clamp(p.z() / std::max(extent.z(), 1.0), 0.0, 1.0));
            Eigen::Vector3f c = (1 - t) * Eigen::Vector3f(0.35f, 0.55f, 0.30f) +
                                t * Eigen::Vector3f(0.85f, 0.82f, 0.75f);
            if (warm) c = 0.6f * c + 0.4f * Eigen::Vector3f(0.95f, 0.55f, 0.25f);
            s.colours.push_back(shade * c);
        }
        meshes.push_back(std::move(s));
    }
    examples::render_png(meshes, view, path);
}

}  // namespace sculpt
