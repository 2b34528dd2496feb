#include "render.h"

#include <algorithm>
#include <array>
#include <vector>

#include "render_meshes.h"

namespace terrain {
namespace {

// Height colours: low green, mid brown, high light grey; t in [0, 1].
Eigen::Vector3f by_height(double t) {
    t = std::clamp(t, 0.0, 1.0);
    const std::array<Eigen::Vector3f, 3> stops = {Eigen::Vector3f(0.30f, 0.55f, 0.25f),
                                                  Eigen::Vector3f(0.55f, 0.45f, 0.30f),
                                                  Eigen::Vector3f(0.90f, 0.90f, 0.88f)};
    const double u = t * 2;
    const int i = std::min(int(u), 1);
    const float a = float(u - i);
    return (1 - a) * stops[std::size_t(i)] + a * stops[std::size_t(i) + 1];
}

// One colour per ring, near to far.
Eigen::Vector3f by_level(int level) {
    static const std::array<Eigen::Vector3f, 9> palette = {
        Eigen::Vector3f(0.85f, 0.20f, 0.15f), Eigen::Vector3f(0.95f, 0.60f, 0.10f),
        Eigen::Vector3f(0.90f, 0.85f, 0.20f), Eigen::Vector3f(0.35f, 0.75f, 0.30f),
        Eigen::Vector3f(0.20f, 0.55f, 0.85f), Eigen::Vector3f(0.45f, 0.30f, 0.80f),
        Eigen::Vector3f(0.70f, 0.35f, 0.70f), Eigen::Vector3f(0.50f, 0.50f, 0.50f),
        Eigen::Vector3f(0.30f, 0.30f, 0.30f)};
    return palette[std::size_t(std::clamp(level, 0, 8))];
}

}  // namespace

void render_png(const TerrainWorld& world, const TerrainWorld::ChunkNormals& normals,
                const std::filesystem::path& path, const RenderParams& params) {
    // The view: from the south-west, above, at the terrain's centre.
    const auto& g = world.source().geometry();
    const Eigen::Vector3d lo = g.origin_world;
    const Eigen::Vector3d extent =
        (g.dims.cast<double>().array() - 1).matrix().cwiseProduct(g.spacing_world);
    const Eigen::Vector3d centre = lo + extent / 2;
    const double size = extent.head<2>().norm();
    examples::View view;
    view.eye = centre + Eigen::Vector3d(-0.45 * size, -0.75 * size, 0.55 * size);
    view.at = centre;
    view.near = 0.05 * size;
    view.far = 4 * size;
    view.width = params.width;
    view.height = params.height;

    // Height colours over the ground's range (caves below it are green).
    const auto [z0, ground_top] = world.field().ground_range();
    const double z1 = ground_top > z0 ? ground_top : z0 + 1;
    std::vector<examples::ShadedMesh> meshes;
    for (std::size_t b = 0; b < world.mesher().brick_count(); ++b) {
        const isoray::IndexedMesh& m = world.mesher().brick_mesh(b).mesh;
        if (m.face_count() == 0) continue;
        examples::ShadedMesh s{&m, normals.at(b), {}};
        const Eigen::Vector3f level_colour = by_level(world.level(b));
        for (const Eigen::Vector3d& p : m.points_world)
            s.colours.push_back(params.by_level ? level_colour
                                                : by_height((p.z() - z0) / (z1 - z0)));
        meshes.push_back(std::move(s));
    }
    examples::render_png(meshes, view, path);
}

}  // namespace terrain
