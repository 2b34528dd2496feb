#include "engine/extract.h"

#include <cmath>
#include <utility>

#include "engine/exceptions.h"
#include "engine/region/mesh_adaptive_region.h"

namespace isoray {
namespace {

void check(const ExtractParams& p) {
    if (p.threads < 0) throw InvalidInput("extract: threads must be >= 0");
    if (p.method == Method::Adaptive && !(p.tolerance >= 0 && std::isfinite(p.tolerance)))
        throw InvalidInput("extract: the adaptive tolerance must be a finite number >= 0");
    if (p.brick != 0 && p.method != Method::Adaptive)
        throw InvalidInput("extract: bricks need the adaptive method");
    if (p.method == Method::MarchingCubes &&
        (p.faces == FaceKind::Quads || p.close_boundary || !p.embedded))
        throw InvalidInput(
            "extract: marching cubes makes triangles on the open box, each in its "
            "cell (no quads, close_boundary or embedded = false)");
}

template <class Stats>
ExtractResult finish(IndexedMesh&& mesh, Method method, const Stats& detail) {
    ExtractResult r;
    r.mesh = std::move(mesh);
    r.stats.method = method;
    r.stats.vertices = r.mesh.points_world.size();
    r.stats.triangles = r.mesh.triangles.size();
    r.stats.quads = r.mesh.quads.size();
    r.stats.detail = detail;
    return r;
}

DualContourParams dual_params(const ExtractParams& p) {
    return {.isovalue = p.isovalue,
            .placement = p.placement,
            .faces = p.faces,
            .close_boundary = p.close_boundary,
            .embedded = p.embedded,
            .policy = p.policy};
}

ExtractResult run(const VolumeView& volume, const ExtractParams& p,
                  DualContourWorkspace* workspace) {
    check(p);
    return with_threads(p.threads, [&]() -> ExtractResult {
        switch (p.method) {
            case Method::Adaptive: {
                const AdaptiveContourParams ap{.isovalue = p.isovalue,
                                               .tolerance = p.tolerance,
                                               .placement = p.placement,
                                               .faces = p.faces,
                                               .close_boundary = p.close_boundary,
                                               .embedded = p.embedded,
                                               .policy = p.policy,
                                               .max_leaf_cells = p.max_leaf_cells};
                if (p.brick > 0) {
                    AdaptiveRegionParams rp{.adaptive = ap, .brick = p.brick};
                    if (p.progress)
                        rp.progress = [&](std::size_t done, std::size_t all) {
                            p.progress(double(done) / double(all));
                        };
                    const VolumeSource source(volume);
                    RegionMesh r = mesh_region(
                        source, cell_grid(volume.geometry, p.close_boundary), rp);
                    return finish(std::move(r.mesh), p.method, r.stats);
                }
                AdaptiveContourResult a = adaptive_contour(volume, ap);
                return finish(std::move(a.mesh), p.method, a.stats);
            }
            case Method::MarchingCubes: {
                MarchingCubesResult m =
                    marching_cubes(volume, {.isovalue = p.isovalue, .policy = p.policy});
                return finish(std::move(m.mesh), p.method, m.stats);
            }
            case Method::Dual:
            default: {
                DualContourResult d = workspace
                                          ? dual_contour(volume, dual_params(p), *workspace)
                                          : dual_contour(volume, dual_params(p));
                return finish(std::move(d.mesh), p.method, d.stats);
            }
        }
    });
}

}  // namespace

void ExtractWorkspace::recycle(ExtractResult&& result) {
    DualContourResult d;
    d.mesh = std::move(result.mesh);
    dual_.recycle(std::move(d));
}

ExtractResult extract(const VolumeView& volume, const ExtractParams& params) {
    return run(volume, params, nullptr);
}

ExtractResult extract(const VolumeView& volume, const ExtractParams& params,
                      ExtractWorkspace& workspace) {
    return run(volume, params, &workspace.dual());
}

}  // namespace isoray
