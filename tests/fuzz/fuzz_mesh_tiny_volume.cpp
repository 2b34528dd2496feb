// libFuzzer target: the meshers on tiny volumes, asserting the mesh
// invariants (a violation aborts, so libFuzzer records the input).
//
// Input: byte 0 the dtype (b % 8), bytes 1–3 the dims (4 + b % 6 each, so
// 4³ to 9³), byte 4 how samples are made (bits 0–2: b % 8 + 1 levels, or
// the raw bytes when 0), byte 5 the isovalue's kind (bits 0–1: a sample's
// value, that value nudged, a midpoint of two samples (nudged when byte 9
// is odd), or bytes 6–13 as a double; the first two and the nudge on
// quantised samples only), bit 2 the placement, bit 3 quads,
// bit 4 the adaptive mesher (tolerance (b >> 5)/2 voxels), bytes 14.. the
// samples (repeated cyclically). A nudge (byte 8) moves the isovalue up
// (bit 0 set) or down by 1 to 8 ulps, or by 1e-10 to 1e-17 of the value
// range: a near-tie, closer to a sample value or a saddle value (0.5 on
// data of 0, 1) than is worth resolving exactly (docs/ties.md: from 1e-9
// of the range to about 1e-6 is still open).
//
// Checked, against references that do not use the meshers' tie paths:
// * dual, closed by padding: closed 2-manifold, no degenerate face or
//   coincident vertex, components and χ equal to the per-cell
//   classification's, every vertex exact or on the tie-perturbed surface;
// * dual, open: 2-manifold, no degenerate face;
// * dual (embedded, the default), closed and open: no two faces cross at
//   float32 coordinates (quads split either way), no pillow left tangled;
// * Sequential and Parallel meshes equal;
// * adaptive (when asked): closed 2-manifold with the dual mesh's topology;
// * Marching Cubes: no degenerate face.
// Non-finite samples are refused first (check_finite: the meshers' stated
// precondition).

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "engine/adaptive/adaptive_contour.h"
#include "engine/baselines/marching_cubes.h"
#include "engine/detail/tie_depth.h"
#include "engine/uniform/dual_contour.h"
#include "tests/fuzz/fuzz_support.h"
#include "tests/support/cell_graph_topology.h"
#include "tests/support/crossing_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/volume_helpers.h"

namespace {

using namespace isoray;

[[noreturn]] void fail(const char* what, double iso) {
    std::fprintf(stderr, "fuzz_mesh_tiny_volume: %s (iso %.17g)\n", what, iso);
    std::abort();
}

template <class T>
void fill(Volume& vol, const std::uint8_t* bytes, std::size_t n, int levels) {
    auto s = vol.samples<T>();
    for (std::size_t i = 0; i < s.size(); ++i) {
        if (levels > 0) {
            s[i] = T(bytes[i % n] % (levels + 1));
            continue;
        }
        unsigned char raw[sizeof(T)];
        for (std::size_t b = 0; b < sizeof(T); ++b)
            raw[b] = bytes[(i * sizeof(T) + b) % n];
        std::memcpy(&s[i], raw, sizeof(T));
    }
}

void check_dual(const VolumeView& v, double iso, const DualContourParams& base) {
    DualContourParams p = base;
    p.close_boundary = true;
    const DualContourResult r = dual_contour(v, p);
    const IndexedMesh& m = r.mesh;
    if (!test::is_closed(m)) fail("closed dual mesh has a boundary", iso);
    if (!test::is_two_manifold(m)) fail("dual mesh not 2-manifold", iso);
    if (test::degenerate_face_count(m) != 0) fail("degenerate dual face", iso);
    if (test::coincident_vertex_count(m) != 0) fail("coincident dual vertices", iso);
    if (r.stats.shallow_tie_vertices != 0) fail("shallow tie vertex", iso);
    if (r.stats.tangled_pillows_left != 0) fail("tangled pillow left", iso);
    if (test::crossing_pairs(test::rounded_to_float32(m)) != 0)
        fail("dual faces cross", iso);
    const ValueRange range = value_range(v);
    const Volume padded = test::padded(v, range.min);
    const test::CellGraphTopology ref = test::cell_graph_topology(padded.view(), iso);
    if (test::euler_characteristic(m) != ref.euler) fail("dual χ differs", iso);
    if (long(test::connected_components(m)) != ref.components)
        fail("dual components differ", iso);
    // Exact, or on f = iso ∓ ε with ε ≤ 1e-3·max|T| of the cell (and the
    // rounding of evaluating it).
    const double bound = (1e-3 + 1e-12) * std::max(range.max - iso, iso - range.min);
    std::size_t inexact = 0;
    for (const Eigen::Vector3d& q : m.points_world) {
        // Exact: within 1e-9 voxel, or a residual at the root solver's bound
        // (near a saddle at iso the distance estimate divides by ~0).
        const double residual = std::abs(test::trilinear_value(padded.view(), q) - iso);
        if (test::voxel_distance_to_surface(padded.view(), iso, q) <= 1e-9 ||
            residual <= 1e-12 * (range.max - range.min))
            continue;
        ++inexact;
        if (!(residual <= bound)) fail("vertex off the surface", iso);
    }
    if (inexact > r.stats.tie_vertices) fail("inexact vertices beyond ties", iso);
    p.policy = ExecutionPolicy::Sequential;
    const DualContourResult s = dual_contour(v, p);
    if (s.mesh.points_world != m.points_world || s.mesh.triangles != m.triangles ||
        s.mesh.quads != m.quads)
        fail("Sequential and Parallel meshes differ", iso);

    p.close_boundary = false;
    p.policy = base.policy;
    const DualContourResult open = dual_contour(v, p);
    if (!test::is_two_manifold(open.mesh)) fail("open dual mesh not 2-manifold", iso);
    if (test::degenerate_face_count(open.mesh) != 0) fail("degenerate open face", iso);
    if (test::crossing_pairs(test::rounded_to_float32(open.mesh)) != 0)
        fail("open dual faces cross", iso);
}

void check_adaptive(const VolumeView& v, double iso, double tolerance,
                    const DualContourParams& base) {
    const AdaptiveContourResult a = adaptive_contour(
        v, {.isovalue = iso, .tolerance = tolerance, .placement = base.placement,
            .faces = base.faces, .close_boundary = true});
    const DualContourResult d = dual_contour(
        v, {.isovalue = iso, .placement = base.placement, .faces = base.faces,
            .close_boundary = true});
    if (!test::is_closed(a.mesh)) fail("adaptive mesh has a boundary", iso);
    if (!test::is_two_manifold(a.mesh)) fail("adaptive mesh not 2-manifold", iso);
    if (test::degenerate_face_count(a.mesh) != 0) fail("degenerate adaptive face", iso);
    if (test::euler_characteristic(a.mesh) != test::euler_characteristic(d.mesh))
        fail("adaptive χ differs from the uniform mesh's", iso);
    if (test::connected_components(a.mesh) != test::connected_components(d.mesh))
        fail("adaptive components differ from the uniform mesh's", iso);
    if (test::crossing_pairs(test::rounded_to_float32(a.mesh)) != 0)
        fail("adaptive faces cross", iso);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 15) return 0;
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(4 + data[1] % 6, 4 + data[2] % 6, 4 + data[3] % 6);
    const DType dtype = DType(data[0] % 8);
    const int levels = data[4] % 8 == 0 ? 0 : data[4] % 8 + 1;
    const std::uint8_t* samples = data + 14;
    const std::size_t n = size - 14;
    return fuzz::rejecting_documented_errors([&] {
        Volume vol(g, dtype);
        switch (dtype) {
            case DType::UInt8: fill<std::uint8_t>(vol, samples, n, levels); break;
            case DType::Int8: fill<std::int8_t>(vol, samples, n, levels); break;
            case DType::UInt16: fill<std::uint16_t>(vol, samples, n, levels); break;
            case DType::Int16: fill<std::int16_t>(vol, samples, n, levels); break;
            case DType::UInt32: fill<std::uint32_t>(vol, samples, n, levels); break;
            case DType::Int32: fill<std::int32_t>(vol, samples, n, levels); break;
            case DType::Float32: fill<float>(vol, samples, n, levels); break;
            case DType::Float64: fill<double>(vol, samples, n, levels); break;
        }
        const VolumeView v = vol.view();
        check_finite(v);
        const ValueRange range = value_range(v);
        if (!(range.min < range.max)) return;  // no surface
        double iso = 0;
        const std::size_t count = v.sample_count();
        const auto sample = [&](std::size_t i) {
            const std::size_t q = i % count;
            const int nx = v.dims().x(), ny = v.dims().y();
            return v.value(int(q % std::size_t(nx)), int(q / std::size_t(nx) % std::size_t(ny)),
                           int(q / (std::size_t(nx) * std::size_t(ny))));
        };
        const auto nudge = [&](double x) {
            const std::uint8_t b = data[8];
            const double up = b & 1 ? 1.0 : -1.0;
            const int k = (b >> 1) % 8;
            if (b & 16) return x + up * std::pow(10.0, -10 - k) * (range.max - range.min);
            for (int i = 0; i <= k; ++i) x = std::nextafter(x, up * HUGE_VAL);
            return x;
        };
        // Ties and near-ties are meshed on quantised fields only: raw bytes
        // make samples of 1e-30 next to 1e37, where no perturbation of iso
        // both keeps a cell's topology and moves its vertices off a tie
        // sample in double (docs/ties.md, "Still open").
        const int kind = data[5] % 4;
        if (levels == 0 && (kind == 0 || kind == 1)) return;
        const bool nudged = levels > 0 && (data[9] & 1);
        switch (kind) {
            case 0: iso = sample(data[6] * 256u + data[7]); break;  // a tie
            case 1: iso = nudge(sample(data[6] * 256u + data[7])); break;
            case 2:
                iso = 0.5 * (sample(data[6]) + sample(data[7]));
                if (nudged) iso = nudge(iso);
                break;
            default: std::memcpy(&iso, data + 6, sizeof iso); break;
        }
        if (!std::isfinite(iso)) return;
        // On raw-byte fields, neither an isovalue within 1e-9 of the range
        // of a sample value it does not equal (same reason).
        for (std::size_t i = 0; levels == 0 && i < count; ++i) {
            const double gap = std::abs(sample(i) - iso);
            if (gap > 0 && gap <= 1e-9 * (range.max - range.min)) return;
        }
        // Under iso − 0⁺ the surface is empty unless min < iso ≤ max.
        if (!(range.min < iso && iso <= range.max)) {
            const DualContourResult r = dual_contour(v, {.isovalue = iso});
            if (!r.mesh.triangles.empty() || !r.mesh.quads.empty())
                fail("surface where the field has no sign change", iso);
            return;
        }
        const DualContourParams base{
            .isovalue = iso,
            .placement = data[5] & 4 ? PlacementMode::Diagonal : PlacementMode::Projected,
            .faces = data[5] & 8 ? FaceKind::Quads : FaceKind::Triangles};
        check_dual(v, iso, base);
        if (data[5] & 16) check_adaptive(v, iso, double(data[5] >> 5) / 2, base);
        const MarchingCubesResult mc = marching_cubes(v, {.isovalue = iso});
        if (test::degenerate_face_count(mc.mesh) != 0) fail("degenerate MC face", iso);
    });
}
