// Meshes a small generated sphere through the installed library with the
// one entry point, isoray::extract: uniform (plain and with a workspace),
// adaptive and Marching Cubes. Exits 0 only if the meshes are non-empty,
// the workspace's equals the plain one, and extract's dual mesh is
// dual_contour's.
#include <utility>

#include "engine/uniform/dual_contour.h"
#include "engine/extract.h"
#include "engine/volume/generate_volume.h"

int main() {
    const isoray::GeneratedVolume g = isoray::generate_volume("gen:sphere:16");
    const isoray::VolumeView v = g.volume.view();
    const isoray::ExtractResult r = isoray::extract(v, {.isovalue = 0.0});
    const isoray::ExtractResult a = isoray::extract(
        v, {.isovalue = 0.0, .method = isoray::Method::Adaptive, .tolerance = 0.5});
    const isoray::ExtractResult m =
        isoray::extract(v, {.isovalue = 0.0, .method = isoray::Method::MarchingCubes});
    isoray::ExtractWorkspace workspace;
    isoray::ExtractResult w = isoray::extract(v, {.isovalue = 0.0}, workspace);
    const bool same = w.mesh == r.mesh && isoray::dual_contour(v, {.isovalue = 0.0}).mesh == r.mesh;
    workspace.recycle(std::move(w));
    return r.mesh.triangles.empty() || a.mesh.triangles.empty() || m.mesh.triangles.empty() ||
                   !same
               ? 1
               : 0;
}
