// Meshes a small generated sphere through the installed library, uniform
// and adaptive, and exits 0 only if both meshes are non-empty.
#include "engine/adaptive_contour.h"
#include "engine/dual_contour.h"
#include "engine/generate_volume.h"

int main() {
    const isoray::GeneratedVolume g = isoray::generate_volume("gen:sphere:16");
    const isoray::DualContourResult r =
        isoray::dual_contour(g.volume.view(), {.isovalue = 0.0});
    const isoray::AdaptiveContourResult a = isoray::adaptive_contour(
        g.volume.view(), {.isovalue = 0.0, .tolerance = 0.5});
    return r.mesh.triangles.empty() || a.mesh.triangles.empty() ? 1 : 0;
}
