#include "engine/adaptive/place_leaf_vertices.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "engine/cell/cell_field.h"
#include "engine/cell/cube.h"
#include "engine/cell/solve_cubic.h"

namespace isoray {
namespace {

using octree::CellKey;
using octree::IndexXyz;

// Coarse leaves handed to one task: a leaf of side s solves 4·s cubics.
constexpr std::size_t kLeafGrain = 64;

static_assert(sizeof(CoarseLeaf) == 96);

class LeafPlacer {
public:
    LeafPlacer(const OctreeGridSampler& grid, const FineSurface& s, double iso)
        : s_(s), iso_(iso), grid_(grid) {}

    // The point of one leaf, in octree index space (voxels).
    void place(const CellKey& key, int depth, const IndexedMesh& fine,
               PlacementMode mode, CoarseLeaf& out) const {
        Eigen::Vector3d target = Eigen::Vector3d::Zero();
        std::size_t n = 0;
        for (std::size_t c = out.cell_begin; c < out.cell_end; ++c)
            for (std::uint32_t k = 0; k < s_.cells[c].vertex_count; ++k, ++n)
                target += grid_.to_index(
                    fine.points_world[s_.cells[c].first_vertex + k]);
        target /= double(n);
        const IndexXyz m = octree::min_corner_finest(key, depth);
        const long size = long(octree::size_finest(key, depth));
        out.normal_world = leaf_normal(fine, out);
        if (mode == PlacementMode::Projected &&
            place_on_normal_ray(m, size, target, out))
            return;
        if (mode == PlacementMode::Projected) out.is_projected_fallback = true;
        double best = std::numeric_limits<double>::infinity();
        // The four main diagonals, from corners 000, 100, 010, 001.
        for (int start : {0, 1, 2, 4}) {
            const int o[3] = {start & 1, start >> 1 & 1, start >> 2 & 1};
            const Eigen::Vector3d a(o[0], o[1], o[2]);
            const Eigen::Vector3d b = Eigen::Vector3d::Ones() - a;
            const int corner_a = cube::corner_at(o[0], o[1], o[2]);
            const int corner_b = cube::corner_at(1 - o[0], 1 - o[1], 1 - o[2]);
            for (long t = 0; t < size; ++t) {
                long cell[3];
                for (int ax = 0; ax < 3; ++ax)
                    cell[ax] = long(m[std::size_t(ax)]) +
                               (o[ax] ? size - 1 - t : t);
                const CellValues tv = cell_values(cell);
                bool pos = false, neg = false;
                for (double x : tv) (x >= 0 ? pos : neg) = true;
                if (!(pos && neg)) continue;
                const Cubic cubic =
                    segment_cubic(trilinear_monomials(tv), a, b);
                SolveCubicParams sp;
                sp.value_at_lo = tv[std::size_t(corner_a)];
                sp.value_at_hi = tv[std::size_t(corner_b)];
                const CubicRoots roots = solve_cubic(cubic, sp);
                for (int r = 0; r < roots.count; ++r) {
                    const Eigen::Vector3d p =
                        Eigen::Vector3d(double(cell[0]), double(cell[1]),
                                        double(cell[2])) +
                        a + roots.t[std::size_t(r)] * (b - a);
                    ++out.crossings;
                    const double d = (p - target).squaredNorm();
                    if (d < best) {
                        best = d;
                        out.position_index = p;
                    }
                }
            }
        }
        // Projected mode falls back to whichever is nearer q: a diagonal
        // crossing or a fine vertex (a ray point of its fine cell).
        if (out.crossings > 0 && mode == PlacementMode::Diagonal) return;
        if (out.crossings == 0) {
            out.is_fallback = true;
            best = std::numeric_limits<double>::infinity();
        }
        for (std::size_t c = out.cell_begin; c < out.cell_end; ++c)
            for (std::uint32_t k = 0; k < s_.cells[c].vertex_count; ++k) {
                const Eigen::Vector3d p = grid_.to_index(
                    fine.points_world[s_.cells[c].first_vertex + k]);
                const double d = (p - target).squaredNorm();
                if (d < best) {
                    best = d;
                    out.position_index = p;
                }
            }
    }

private:
    // The leaf's surface normal: the sum of its fine faces' area vectors
    // (world units; every face of a coarse leaf's fine vertices is a quad).
    Eigen::Vector3d leaf_normal(const IndexedMesh& fine,
                                const CoarseLeaf& leaf) const {
        const std::size_t nt = fine.triangles.size();
        Eigen::Vector3d normal = Eigen::Vector3d::Zero();
        for (std::size_t c = leaf.cell_begin; c < leaf.cell_end; ++c) {
            const std::uint32_t v = s_.cells[c].first_vertex;
            for (std::uint32_t i = s_.face_offset[v]; i < s_.face_offset[v + 1];
                 ++i) {
                const std::uint32_t f = s_.faces[i];
                if (f < nt) continue;
                const auto& q = fine.quads[f - nt];
                const auto p = [&](int k) {
                    return fine.points_world[q[std::size_t(k)]];
                };
                normal += (p(2) - p(0)).cross(p(3) - p(1));
            }
        }
        return normal;
    }

    // T = f − iso at the corners of fine cell c (cube.h order).
    CellValues cell_values(const long* c) const {
        CellValues tv{};
        for (int q = 0; q < 8; ++q) {
            const auto& off = cube::kCornerOffset[std::size_t(q)];
            tv[std::size_t(q)] =
                grid_(c[0] + off[0], c[1] + off[1], c[2] + off[2]) - iso_;
        }
        return tv;
    }

    // Projected mode: the line through `target` along the leaf's surface
    // normal (the sum of its fine faces' area vectors), clipped to the leaf
    // and walked fine cell by fine cell (the pieces between the line's
    // crossings with the grid planes); each piece's cubic is solved and the
    // root nearest `target` kept. False if the line meets no surface.
    bool place_on_normal_ray(const IndexXyz& m, long size,
                             const Eigen::Vector3d& target,
                             CoarseLeaf& out) const {
        Eigen::Vector3d normal =
            out.normal_world.cwiseProduct(grid_.view.geometry.spacing_world);
        if (!(normal.norm() > 0)) return false;
        normal.normalize();
        // Clip target + s·normal to the leaf box [m, m + size]³.
        double s0 = -std::numeric_limits<double>::infinity();
        double s1 = std::numeric_limits<double>::infinity();
        for (int a = 0; a < 3; ++a) {
            const double lo = double(m[std::size_t(a)]);
            const double hi = lo + double(size);
            if (normal[a] == 0) {
                if (target[a] < lo || target[a] > hi) return false;
                continue;
            }
            double ta = (lo - target[a]) / normal[a];
            double tb = (hi - target[a]) / normal[a];
            if (ta > tb) std::swap(ta, tb);
            s0 = std::max(s0, ta);
            s1 = std::min(s1, tb);
        }
        if (!(s0 < s1)) return false;
        // Breaks where the line crosses a grid plane.
        std::vector<double> breaks = {s0, s1};
        for (int a = 0; a < 3; ++a) {
            if (normal[a] == 0) continue;
            const double lo = double(m[std::size_t(a)]);
            for (long k = 1; k < size; ++k) {
                const double t = (lo + double(k) - target[a]) / normal[a];
                if (t > s0 && t < s1) breaks.push_back(t);
            }
        }
        std::sort(breaks.begin(), breaks.end());
        double best = std::numeric_limits<double>::infinity();
        bool found = false;
        for (std::size_t i = 0; i + 1 < breaks.size(); ++i) {
            const double ta = breaks[i], tb = breaks[i + 1];
            if (!(tb > ta)) continue;
            const Eigen::Vector3d mid = target + 0.5 * (ta + tb) * normal;
            long c[3];
            for (int a = 0; a < 3; ++a)
                c[a] = std::clamp(long(std::floor(mid[a])),
                                  long(m[std::size_t(a)]),
                                  long(m[std::size_t(a)]) + size - 1);
            const CellValues tv = cell_values(c);
            const Eigen::Vector3d origin{static_cast<double>(c[0]),
                                         static_cast<double>(c[1]),
                                         static_cast<double>(c[2])};
            const Eigen::Vector3d a = target + ta * normal - origin;
            const Eigen::Vector3d b = target + tb * normal - origin;
            const CubicRoots roots =
                solve_cubic(segment_cubic(trilinear_monomials(tv), a, b));
            for (int r = 0; r < roots.count; ++r) {
                const double t = roots.t[std::size_t(r)];
                const Eigen::Vector3d p = origin + a + t * (b - a);
                const double d = (p - target).squaredNorm();
                if (d < best) {
                    best = d;
                    out.position_index = p;
                    found = true;
                }
            }
        }
        return found;
    }

    const FineSurface& s_;
    double iso_;
    const OctreeGridSampler& grid_;
};

}  // namespace

PlaceLeafVerticesResult place_leaf_vertices(
    const OctreeGridSampler& grid, const FineSurface& surface,
    const IndexedMesh& fine, const octree::Octree& tree,
    std::vector<CoarseLeaf>&& previous, std::span<const CellKey> previous_keys,
    const PlaceLeafVerticesParams& params) {
    PlaceLeafVerticesResult r;
    const int depth = tree.depth();
    // Counted first, so the array is allocated once at its size.
    r.coarse_of_leaf.assign(tree.leaf_count(), kNotCoarse);
    std::uint32_t n_coarse = 0;
    for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
        const CellKey key = tree.leaves()[l];
        if (key.level == depth) continue;
        const auto [b, e] = surface.cells_in(key);
        if (b != e) r.coarse_of_leaf[l] = n_coarse++;
    }
    std::vector<CoarseLeaf>& coarse = r.leaves;
    coarse.reserve(n_coarse);
    std::vector<CoarseLeaf> kept = std::move(previous);
    std::vector<std::uint32_t> to_place;
    std::size_t old = 0;
    for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
        if (r.coarse_of_leaf[l] == kNotCoarse) continue;
        const CellKey key = tree.leaves()[l];
        const auto [b, e] = surface.cells_in(key);
        const std::uint64_t code = octree::finest_code(key, depth);
        while (old < previous_keys.size() &&
               octree::finest_code(previous_keys[old], depth) < code)
            ++old;
        if (old < previous_keys.size() && previous_keys[old] == key) {
            coarse.push_back(kept[old]);
            coarse.back().leaf = std::uint32_t(l);
            continue;
        }
        CoarseLeaf c;
        c.leaf = std::uint32_t(l);
        c.cell_begin = std::uint32_t(b);
        c.cell_end = std::uint32_t(e);
        c.representative = std::numeric_limits<std::uint32_t>::max();
        for (std::size_t q = b; q < e; ++q)
            c.representative =
                std::min(c.representative, surface.cells[q].first_vertex);
        to_place.push_back(std::uint32_t(coarse.size()));
        coarse.push_back(c);
    }
    kept = decltype(kept)();  // its survivors are copied
    const LeafPlacer placer(grid, surface, params.isovalue);
    parallel_for(params.policy, to_place.size(), kLeafGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            CoarseLeaf& c = coarse[to_place[i]];
            placer.place(tree.leaves()[c.leaf], depth, fine, params.placement, c);
        }
    });
    r.stats.coarse_vertices = coarse.size();
    r.stats.placed = to_place.size();
    for (const CoarseLeaf& c : coarse) {
        r.stats.diagonal_crossings += std::size_t(c.crossings);
        r.stats.vertex_fallbacks += c.is_fallback;
        r.stats.projected_fallbacks += c.is_projected_fallback;
    }
    return r;
}

}  // namespace isoray
