#include "engine/adaptive_contour.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "engine/cell_field.h"
#include "engine/cube.h"
#include "engine/exceptions.h"
#include "engine/solve_cubic.h"
#include "engine/split_quads.h"

namespace isoray {
namespace {

using octree::CellKey;
using octree::IndexXyz;

// Coarse leaves handed to one task: a leaf of side s solves 4·s cubics.
constexpr std::size_t kLeafGrain = 64;
// Fine vertices handed to one task for the leaf look-up (a binary search).
constexpr std::size_t kVertexGrain = 8192;

struct CoarseLeaf {
    std::uint32_t leaf = 0;
    std::size_t cell_begin = 0, cell_end = 0;  //!< FineSurface::cells range
    std::uint32_t representative = 0;          //!< smallest fine vertex
    Eigen::Vector3d position_index = Eigen::Vector3d::Zero();
    bool is_fallback = false;
    int crossings = 0;
};

class LeafPlacer {
public:
    LeafPlacer(const VolumeView& v, const FineSurface& s, double iso)
        : s_(s), iso_(iso), grid_(v, s.lo) {}

    const OctreeGridSampler& grid() const { return grid_; }

    // Step 3 of the file comment, in octree index space (voxels).
    void place(const CellKey& key, int depth, const IndexedMesh& fine,
               CoarseLeaf& out) const {
        Eigen::Vector3d target = Eigen::Vector3d::Zero();
        std::size_t n = 0;
        for (std::size_t c = out.cell_begin; c < out.cell_end; ++c)
            for (std::uint32_t k = 0; k < s_.cells[c].vertex_count; ++k, ++n)
                target += grid_.to_index(
                    fine.points_world[s_.cells[c].first_vertex + k]);
        target /= double(n);
        const IndexXyz m = octree::min_corner_finest(key, depth);
        const long size = long(octree::size_finest(key, depth));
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
                CellValues tv{};
                bool pos = false, neg = false;
                for (int q = 0; q < 8; ++q) {
                    const auto& off = cube::kCornerOffset[std::size_t(q)];
                    tv[std::size_t(q)] = grid_(cell[0] + off[0],
                                                cell[1] + off[1],
                                                cell[2] + off[2]) -
                                         iso_;
                    (tv[std::size_t(q)] >= 0 ? pos : neg) = true;
                }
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
        if (out.crossings > 0) return;
        out.is_fallback = true;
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
    const FineSurface& s_;
    double iso_;
    OctreeGridSampler grid_;
};

}  // namespace

AdaptiveContourResult adaptive_contour(const VolumeView& volume,
                                       const AdaptiveContourParams& params) {
    if (!(params.tolerance >= 0) || !std::isfinite(params.tolerance))
        throw InvalidInput("adaptive_contour: the tolerance must be a finite "
                           "number of voxels ≥ 0");
    DualContourParams dp;
    dp.isovalue = params.isovalue;
    dp.placement = params.placement;
    dp.faces = FaceKind::Quads;
    dp.close_boundary = params.close_boundary;
    dp.record_vertex_cells = true;
    dp.policy = params.policy;
    using Clock = std::chrono::steady_clock;
    const auto since = [](Clock::time_point t) {
        return std::chrono::duration<double>(Clock::now() - t).count();
    };
    auto t = Clock::now();
    DualContourResult fine = dual_contour(volume, dp);
    const double fine_seconds = since(t);
    t = Clock::now();
    const FineSurface surface = index_fine_surface(
        volume, fine, params.isovalue, params.close_boundary);
    BuildOctreeParams bp;
    bp.isovalue = params.isovalue;
    bp.tolerance = params.tolerance;
    bp.close_boundary = params.close_boundary;
    bp.policy = params.policy;
    BuildOctreeResult built =
        build_octree(volume, surface, fine.mesh, bp);

    AdaptiveContourResult out{{}, {}, std::move(built.tree), surface.lo, {}};
    AdaptiveContourStats& st = out.stats;
    st.seconds.fine_mesh = fine_seconds;
    st.seconds.build_octree = since(t);
    t = Clock::now();
    st.fine = fine.stats;
    st.octree = std::move(built.stats);
    const octree::Octree& tree = out.tree;
    const int depth = tree.depth();

    // Coarse leaves holding surface, in leaf order.
    std::vector<CoarseLeaf> coarse;
    std::vector<std::uint32_t> coarse_of_leaf(tree.leaf_count(), kNoLeaf);
    for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
        const CellKey key = tree.leaves()[l];
        if (key.level == depth) continue;
        const auto [b, e] = surface.cells_in(key);
        if (b == e) continue;
        CoarseLeaf c;
        c.leaf = std::uint32_t(l);
        c.cell_begin = b;
        c.cell_end = e;
        c.representative = std::numeric_limits<std::uint32_t>::max();
        for (std::size_t q = b; q < e; ++q)
            c.representative =
                std::min(c.representative, surface.cells[q].first_vertex);
        coarse_of_leaf[l] = std::uint32_t(coarse.size());
        coarse.push_back(c);
    }
    const LeafPlacer placer(volume, surface, params.isovalue);
    parallel_for(params.policy, coarse.size(), kLeafGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c)
            placer.place(tree.leaves()[coarse[c].leaf], depth, fine.mesh,
                         coarse[c]);
    });
    for (const CoarseLeaf& c : coarse) {
        st.diagonal_crossings += std::size_t(c.crossings);
        st.vertex_fallbacks += c.is_fallback;
    }
    st.coarse_vertices = coarse.size();
    st.seconds.place = since(t);
    t = Clock::now();

    // Fine vertex → leaf → output representative.
    const std::size_t nv = fine.mesh.points_world.size();
    std::vector<std::uint32_t> leaf_of(nv, kNoLeaf), rep(nv, 0);
    parallel_for(params.policy, nv, kVertexGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t v = b; v < e; ++v) {
            rep[v] = std::uint32_t(v);
            const std::uint32_t c = surface.vertex_cell[v];
            if (c == kNoFineCell) continue;
            const FineCell& cell = surface.cells[c];
            const auto leaf = tree.find_leaf({cell.x, cell.y, cell.z});
            leaf_of[v] = leaf->index;
            const std::uint32_t k = coarse_of_leaf[leaf->index];
            if (k != kNoLeaf) rep[v] = coarse[k].representative;
        }
    });
    std::vector<Eigen::Vector3d> position = fine.mesh.points_world;
    for (const CoarseLeaf& c : coarse)
        position[c.representative] = placer.grid().to_world(c.position_index);

    // Faces with their vertices replaced; a polygon keeps its vertices in
    // order with runs of one vertex merged (cyclically).
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<std::array<std::uint32_t, 4>> quads;
    const auto emit = [&](const std::uint32_t* f, int n) {
        std::uint32_t v[4];
        int k = 0;
        for (int i = 0; i < n; ++i) {
            const std::uint32_t x = rep[f[i]];
            if (k == 0 || v[k - 1] != x) v[k++] = x;
        }
        while (k > 1 && v[k - 1] == v[0]) --k;
        if (k < 3) {
            ++st.collapsed_faces;
            return;
        }
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < i; ++j)
                if (v[i] == v[j]) {
                    ++st.pinched_faces;
                    return;
                }
        if (k == 3) tris.push_back({v[0], v[1], v[2]});
        else quads.push_back({v[0], v[1], v[2], v[3]});
    };
    for (const auto& t : fine.mesh.triangles) emit(t.data(), 3);
    for (const auto& q : fine.mesh.quads) emit(q.data(), 4);

    // Keep the referenced vertices, in fine order.
    std::vector<std::uint32_t> index(nv, kNoLeaf);
    for (const auto& t : tris)
        for (auto x : t) index[x] = 0;
    for (const auto& q : quads)
        for (auto x : q) index[x] = 0;
    IndexedMesh& mesh = out.mesh;
    for (std::size_t v = 0; v < nv; ++v)
        if (index[v] == 0) {
            index[v] = std::uint32_t(mesh.points_world.size());
            mesh.points_world.push_back(position[v]);
            out.vertex_leaf.push_back(leaf_of[v]);
        }
    for (auto& t : tris)
        for (auto& x : t) x = index[x];
    for (auto& q : quads)
        for (auto& x : q) x = index[x];
    mesh.triangles = std::move(tris);
    mesh.quads = std::move(quads);
    if (params.faces == FaceKind::Triangles) split_quads(mesh, params.policy);
    st.vertices = mesh.points_world.size();
    st.triangles = mesh.triangles.size();
    st.quads = mesh.quads.size();
    st.seconds.connect = since(t);
    return out;
}

}  // namespace isoray
