#include "engine/adaptive/fit_leaf_cone.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Geometry>

#include "engine/cell/cell_field.h"
#include "engine/cell/cube.h"
#include "engine/detail/tie_depth.h"
#include "octree/octree.h"

namespace isoray {
namespace {

// Coarse leaves handed to one task, as for placement (place_leaf_vertices.cpp):
// each fit scores many cones, so 64 leaves outweigh a task's scheduling cost.
constexpr std::size_t kConeLeafGrain = 64;

// The root of the finest field nearest `from` on the axis-parallel line
// through it inside the leaf box [m, m + size]³, along the axis of the
// largest gradient component at `from` (octree index space).
bool root_on_axis_line(const OctreeGridSampler& grid, double iso, const octree::IndexXyz& m,
                       long size, const Eigen::Vector3d& from, Eigen::Vector3d& out) {
    long c[3];
    for (int a = 0; a < 3; ++a)
        c[a] = std::clamp(long(std::floor(from[a])), long(m[std::size_t(a)]),
                          long(m[std::size_t(a)]) + size - 1);
    CellValues tv{};
    for (int q = 0; q < 8; ++q) {
        const auto& off = cube::kCornerOffset[std::size_t(q)];
        tv[std::size_t(q)] = grid(c[0] + off[0], c[1] + off[1], c[2] + off[2]) - iso;
    }
    const Eigen::Vector3d local = from - Eigen::Vector3d(double(c[0]), double(c[1]), double(c[2]));
    Eigen::Index axis = 0;
    trilinear_gradient(trilinear_monomials(tv), local).cwiseAbs().maxCoeff(&axis);
    const int u = int(axis + 1) % 3, v = int(axis + 2) % 3;
    // f − iso where the line meets grid plane k of `axis`: bilinear in the
    // other two coordinates, within the fine cells the line runs through.
    const double fu = local[u], fv = local[v];
    const auto at = [&](long k) {
        const auto sample = [&](long du, long dv) {
            long q[3];
            q[axis] = k;
            q[u] = c[u] + du;
            q[v] = c[v] + dv;
            return grid(q[0], q[1], q[2]) - iso;
        };
        return lerp(lerp(sample(0, 0), sample(1, 0), fu), lerp(sample(0, 1), sample(1, 1), fu),
                    fv);
    };
    const long lo = long(m[std::size_t(axis)]), hi = lo + size;
    double best = std::numeric_limits<double>::infinity();
    bool found = false;
    double f0 = at(lo);
    for (long k = lo; k < hi; ++k) {
        const double f1 = at(k + 1);
        if ((f0 < 0.0) != (f1 < 0.0)) {
            Eigen::Vector3d x = from;
            x[axis] = double(k) + f0 / (f0 - f1);
            const double d = std::abs(x[axis] - from[axis]);
            if (d < best) best = d, out = x, found = true;
        }
        f0 = f1;
    }
    return found;
}

}  // namespace

FitLeafConeResult fit_leaf_cone(const OctreeGridSampler& grid, const octree::CellKey& key,
                                int depth, std::span<const detail::ConeChord> chords,
                                const Eigen::Vector3d& start_index,
                                const Eigen::Vector3d& normal_world,
                                const FitLeafConeParams& params) {
    const double fit = kConeFitCosine;
    const auto world = [&](const Eigen::Vector3d& x) { return grid.to_world(x); };
    FitLeafConeResult r;
    r.apex_index = start_index;
    r.before = r.after = detail::cone_score(world(start_index), chords, fit);
    if (r.before.thin == 0) return r;
    const octree::IndexXyz m = octree::min_corner_finest(key, depth);
    const long size = long(octree::size_finest(key, depth));
    const auto acceptable = [&](const Eigen::Vector3d& x) {
        const Eigen::Vector3d apex = world(x);
        const Eigen::Vector3d p = grid.to_index(detail::rounded_to_float32(apex));
        for (int a = 0; a < 3; ++a) {
            const double lo = double(m[std::size_t(a)]);
            if (!(p[a] > lo + params.min_depth && p[a] < lo + double(size) - params.min_depth))
                return false;
        }
        for (const detail::ConeChord& c : chords)
            if (!((c.p - apex).cross(c.q - apex).dot(normal_world) > 0)) return false;
        return true;
    };
    if (!acceptable(start_index)) return r;
    for (int round = 0; round < detail::kConeFitRounds && r.after.thin > 0; ++round) {
        const Eigen::Vector3d centre = r.apex_index;
        const Eigen::Vector3d apex = world(centre);
        bool improved = false;
        for (const detail::ConeChord& c : chords) {
            if (detail::smallest_angle_cosine((c.p - apex).squaredNorm(),
                                              (c.q - apex).squaredNorm(), c.length2) <= fit)
                continue;
            const Eigen::Vector3d mid = grid.to_index(0.5 * (c.p + c.q));
            for (double s : detail::kConeFitSteps) {
                Eigen::Vector3d x;
                if (!root_on_axis_line(grid, params.isovalue, m, size,
                                       centre + s * (mid - centre), x))
                    continue;
                if (!acceptable(x)) continue;
                const auto w = detail::cone_score(world(x), chords, fit, r.after.thin);
                if (!(w < r.after)) continue;
                r.after = w;
                r.apex_index = x;
                improved = true;
                if (r.after.thin == 0) break;
            }
            if (r.after.thin == 0) break;
        }
        r.moved |= improved;
        if (!improved) break;
    }
    return r;
}

std::size_t fit_leaf_cones(const OctreeGridSampler& grid, const octree::Octree& tree,
                           const CollapseEmbeddedResult& collapsed,
                           const IndexedMesh& embedded_fine,
                           std::span<CoarseLeaf> leaves,
                           const FitLeafConesParams& params) {
    // Each leaf's rim entries, CSR by leaf.
    const std::vector<std::uint32_t> rim_begin = rim_offsets(collapsed, tree.leaf_count());
    const auto& P = embedded_fine.points_world;
    std::vector<std::uint8_t> moved(leaves.size(), 0);
    parallel_for(params.policy, leaves.size(), kConeLeafGrain,
                 [&](std::size_t b, std::size_t e) {
        std::vector<detail::ConeChord> chords;
        for (std::size_t k = b; k < e; ++k) {
            const std::uint32_t l = leaves[k].leaf;
            chords.clear();
            for (std::uint32_t i = rim_begin[l]; i < rim_begin[l + 1]; ++i)
                chords.push_back(detail::cone_chord(P[collapsed.rim[i][1]],
                                                    P[collapsed.rim[i][2]]));
            const FitLeafConeResult f = fit_leaf_cone(
                grid, tree.leaves()[l], tree.depth(), chords,
                leaves[k].position_index, leaves[k].normal_world,
                {.isovalue = params.isovalue, .min_depth = params.min_depth});
            leaves[k].apex_index = f.apex_index;
            moved[k] = f.moved;
        }
    });
    return std::size_t(std::count(moved.begin(), moved.end(), 1));
}

}  // namespace isoray
