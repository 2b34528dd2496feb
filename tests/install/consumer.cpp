// Meshes a small generated sphere through the installed library, uniform
// (plain and with a workspace) and adaptive, and exits 0 only if the meshes
// are non-empty and the workspace's equals the plain one.
#include <utility>

#include "engine/adaptive_contour.h"
#include "engine/dual_contour.h"
#include "engine/generate_volume.h"

int main() {
    const isoray::GeneratedVolume g = isoray::generate_volume("gen:sphere:16");
    const isoray::DualContourResult r =
        isoray::dual_contour(g.volume.view(), {.isovalue = 0.0});
    const isoray::AdaptiveContourResult a = isoray::adaptive_contour(
        g.volume.view(), {.isovalue = 0.0, .tolerance = 0.5});
    isoray::DualContourWorkspace workspace;
    isoray::DualContourResult w =
        isoray::dual_contour(g.volume.view(), {.isovalue = 0.0}, workspace);
    const bool same = w.mesh == r.mesh;
    workspace.recycle(std::move(w));
    return r.mesh.triangles.empty() || a.mesh.triangles.empty() || !same ? 1 : 0;
}
