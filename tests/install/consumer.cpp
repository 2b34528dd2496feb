// Meshes a small generated sphere through the installed library and exits
// 0 only if the mesh is non-empty.
#include "engine/dual_contour.h"
#include "engine/generate_volume.h"

int main() {
    const isoray::GeneratedVolume g = isoray::generate_volume("gen:sphere:16");
    const isoray::DualContourResult r =
        isoray::dual_contour(g.volume.view(), {.isovalue = 0.0});
    return r.mesh.triangles.empty() ? 1 : 0;
}
