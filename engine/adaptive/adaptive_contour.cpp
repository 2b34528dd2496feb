#include "engine/adaptive/adaptive_contour.h"

#include "engine/adaptive/index_fine_surface.h"
#include "engine/mesh/compact_vertices.h"
#include "engine/detail/stopwatch.h"

#include "engine/uniform/detail/fine_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include "engine/cell/cell_field.h"
#include "engine/adaptive/collapse_embedded.h"
#include "engine/cell/cube.h"
#include "engine/detail/cone_score.h"
#include "engine/detail/huge_pages.h"
#include "engine/detail/tie_depth.h"
#include "engine/exceptions.h"
#include "engine/adaptive/fit_leaf_cone.h"
#include "engine/cell/solve_cubic.h"
#include "engine/mesh/split_quads.h"

namespace isoray {
namespace {

using octree::CellKey;
using octree::IndexXyz;

// Coarse leaves handed to one task: a leaf of side s solves 4·s cubics.
constexpr std::size_t kLeafGrain = 64;
// Fine vertices handed to one task for the leaf look-up (a binary search).
constexpr std::size_t kVertexGrain = 8192;
// Octree builds: the first and the refinements for folded leaves; each
// splits every folded leaf, so the folds move to finer leaves (the finest
// level has none to fix).
constexpr int kMaxRounds = 8;

// One per coarse leaf holding surface, and a round's array is built while
// the last round's is alive: fields ordered so that only the tail pads.
struct CoarseLeaf {
    //! The leaf's point (step 3), a function of the leaf alone.
    Eigen::Vector3d position_index = Eigen::Vector3d::Zero();
    //! Embedded meshes: the vertex of the leaf's cone, the point moved for
    //! the round's rim (fit_leaf_cone.h); else position_index.
    Eigen::Vector3d apex_index = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_world = Eigen::Vector3d::Zero();  //!< unnormalised
    std::uint32_t leaf = 0;
    std::uint32_t cell_begin = 0, cell_end = 0;  //!< FineSurface::cells range
    std::uint32_t representative = 0;            //!< smallest fine vertex
    std::int32_t crossings = 0;
    bool is_fallback = false;            //!< no diagonal crossing either
    bool is_projected_fallback = false;  //!< normal ray missed
};
static_assert(sizeof(CoarseLeaf) == 96);

// Twice the area vector of face f (n = 3 or 4 vertices) at `position`.
template <class Position>
Eigen::Vector3d face_area(const std::uint32_t* f, int n, const Position& position) {
    const auto p = [&](int i) -> Eigen::Vector3d { return position(f[i]); };
    return n == 3 ? Eigen::Vector3d((p(1) - p(0)).cross(p(2) - p(0)))
                  : Eigen::Vector3d((p(2) - p(0)).cross(p(3) - p(1)));
}

// The output mesh of `tris` and `quads` (over n fine vertices): the
// vertices they use, in fine order, at position(v) in leaf(v); quads split
// in triangles mode.
template <class Position, class Leaf>
void assemble(std::vector<std::array<std::uint32_t, 3>>&& tris,
              std::vector<std::array<std::uint32_t, 4>>&& quads, std::size_t n,
              const Position& position, const Leaf& leaf,
              const AdaptiveContourParams& params, AdaptiveContourResult& out) {
    const std::vector<std::uint32_t> kept = compact_vertices(n, tris, quads);
    IndexedMesh& mesh = out.mesh;
    detail::reserve_on_huge_pages(mesh.points_world, kept.size());
    detail::reserve_on_huge_pages(out.vertex_leaf, kept.size());
    for (const std::uint32_t v : kept) {
        mesh.points_world.push_back(position(v));
        out.vertex_leaf.push_back(leaf(v));
    }
    mesh.triangles = std::move(tris);
    mesh.quads = std::move(quads);
    if (params.faces == FaceKind::Triangles) split_quads(mesh, params.policy);
    out.stats.vertices = mesh.points_world.size();
    out.stats.triangles = mesh.triangles.size();
    out.stats.quads = mesh.quads.size();
}

class LeafPlacer {
public:
    LeafPlacer(const VolumeView& v, const FineSurface& s, double iso)
        : s_(s), iso_(iso), grid_(v, s.lo) {}

    const OctreeGridSampler& grid() const { return grid_; }

    // Step 3 of the file comment, in octree index space (voxels).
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
    // The leaf rules and placement read the plain dual mesh (one vertex per
    // surface piece per cell, quads around cut edges); an embedded mesh is
    // the embedded fine mesh collapsed (collapse_embedded.h).
    dp.embedded = false;
    dp.policy = params.policy;
    using detail::Clock;
    auto t = Clock::now();
    detail::FineMesh fine = detail::dual_contour_with_cells(volume, dp);
    detail::FineMesh emb;
    if (params.embedded) {
        DualContourParams ep = dp;
        ep.embedded = true;
        emb = detail::dual_contour_with_cells(volume, ep);
    }
    const double fine_seconds = detail::seconds_since(t);
    t = Clock::now();
    FineSurface surface = index_fine_surface(
        volume, fine, params.isovalue, params.close_boundary);
    // The index holds its own copy, a third of the size.
    fine.vertex_cell = decltype(fine.vertex_cell)();
    BuildOctreeParams bp;
    bp.isovalue = params.isovalue;
    bp.tolerance = params.tolerance;
    bp.close_boundary = params.close_boundary;
    bp.policy = params.policy;
    const LeafPlacer placer(volume, surface, params.isovalue);
    const std::size_t nv = fine.mesh.points_world.size();

    AdaptiveContourStats st;
    st.fine = params.embedded ? emb.stats : fine.stats;
    // Embedded: how deep inside its leaf a coarse vertex must lie (cell
    // units) for its cone to stay off the leaf's faces once written as
    // float32.
    const double margin = detail::float32_tie_depth(
        volume, Eigen::Vector3d::Constant(double(surface.lo)),
        Eigen::Vector3d(double(surface.lo + long(surface.box.dims_finest[0])),
                        double(surface.lo + long(surface.box.dims_finest[1])),
                        double(surface.lo + long(surface.box.dims_finest[2]))));
    // The last round's collapse (embedded meshes).
    CollapseEmbeddedResult collapsed;
    st.seconds.fine_mesh = fine_seconds;
    // Plain meshes: per fine vertex and per fine face, advised for huge
    // pages (see huge_pages.h); a fine face gives at most one triangle or
    // quad. (Embedded meshes collapse into `collapsed` instead.)
    std::vector<std::uint32_t> leaf_of, rep;
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<std::array<std::uint32_t, 4>> quads;
    if (!params.embedded) {
        detail::assign_on_huge_pages(leaf_of, nv, kNoLeaf);
        detail::assign_on_huge_pages(rep, nv, 0u);
        detail::reserve_on_huge_pages(tris, fine.mesh.face_count());
        detail::reserve_on_huge_pages(quads, fine.mesh.quads.size());
    }
    // Per leaf of the round's tree: its index in `coarse`, or kNoLeaf.
    std::vector<std::uint32_t> coarse_of_leaf;
    // A coarse leaf's representative is placed at the leaf's point; every
    // other fine vertex keeps its fine point. Looked up, not copied (24
    // bytes per fine vertex).
    // Embedded: a coarse leaf's vertex (the fine vertex collapse_embedded
    // chose) is at the leaf's point, every other vertex at its fine one.
    const auto embedded_position_of = [&](const std::vector<CoarseLeaf>& coarse,
                                          std::uint32_t x) -> Eigen::Vector3d {
        const std::uint32_t l = collapsed.leaf_of[x];
        if (l != kNoCollapseLeaf && collapsed.leaf_vertex[l] == x)
            return placer.grid().to_world(coarse[coarse_of_leaf[l]].apex_index);
        return emb.mesh.points_world[x];
    };
    const auto position_of = [&](const std::vector<CoarseLeaf>& coarse,
                                 std::uint32_t x) -> Eigen::Vector3d {
        const std::uint32_t l = leaf_of[x];
        const std::uint32_t k = l == kNoLeaf ? kNoLeaf : coarse_of_leaf[l];
        if (k == kNoLeaf || coarse[k].representative != x)
            return fine.mesh.points_world[x];
        return placer.grid().to_world(coarse[k].position_index);
    };
    std::optional<BuildOctreeResult> built;
    std::vector<CellKey> folded_leaves;
    std::vector<CoarseLeaf> placed;  // the last round's, with their keys
    std::vector<CellKey> placed_keys;
    for (int round = 0;; ++round) {
        // Later rounds split only the folded leaves: the rules' answers
        // elsewhere cannot change (gen:gyroid:256 at tolerance 0.5 takes two
        // rounds, and a rebuild would cost as much as the first).
        if (round == 0)
            built.emplace(build_octree(volume, surface, fine.mesh, bp));
        else
            built.emplace(refine_octree(volume, surface, fine.mesh,
                                        std::move(*built), folded_leaves, bp));
        st.octree = built->stats;
        st.seconds.build_octree += detail::seconds_since(t);
        t = Clock::now();
        const octree::Octree& tree = built->tree;
        const int depth = tree.depth();

        // Coarse leaves holding surface, in leaf order. A leaf the last
        // round placed is still a leaf unless it folded, and its point
        // depends on the leaf alone, so it keeps it; the rest are placed.
        // Counted first, so the array is allocated once at its size.
        coarse_of_leaf.assign(tree.leaf_count(), kNoLeaf);
        std::uint32_t n_coarse = 0;
        for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
            const CellKey key = tree.leaves()[l];
            if (key.level == depth) continue;
            const auto [b, e] = surface.cells_in(key);
            if (b != e) coarse_of_leaf[l] = n_coarse++;
        }
        std::vector<CoarseLeaf> coarse;
        coarse.reserve(n_coarse);
        std::vector<std::uint32_t> to_place;
        std::size_t old = 0;
        for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
            if (coarse_of_leaf[l] == kNoLeaf) continue;
            const CellKey key = tree.leaves()[l];
            const auto [b, e] = surface.cells_in(key);
            const std::uint64_t code = octree::finest_code(key, depth);
            while (old < placed_keys.size() &&
                   octree::finest_code(placed_keys[old], depth) < code)
                ++old;
            if (old < placed_keys.size() && placed_keys[old] == key) {
                coarse.push_back(placed[old]);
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
        placed = decltype(placed)();  // its survivors are copied
        parallel_for(params.policy, to_place.size(), kLeafGrain,
                     [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                CoarseLeaf& c = coarse[to_place[i]];
                placer.place(tree.leaves()[c.leaf], depth, fine.mesh,
                             params.placement, c);
            }
        });
        st.diagonal_crossings = st.vertex_fallbacks = st.projected_fallbacks = 0;
        for (const CoarseLeaf& c : coarse) {
            st.diagonal_crossings += std::size_t(c.crossings);
            st.vertex_fallbacks += c.is_fallback;
            st.projected_fallbacks += c.is_projected_fallback;
        }
        st.coarse_vertices = coarse.size();
        st.seconds.place += detail::seconds_since(t);
        t = Clock::now();

        if (params.embedded) {
            std::vector<std::uint8_t> is_coarse(tree.leaf_count(), 0);
            for (const CoarseLeaf& c : coarse) is_coarse[c.leaf] = 1;
            collapsed = collapse_embedded(tree, emb.mesh, emb.vertex_cell,
                                          emb.vertex_edge, is_coarse,
                                          {params.policy});
            st.collapsed_faces = collapsed.stats.collapsed_faces;
            st.face_points = collapsed.stats.face_points;
            st.chord_splits = collapsed.stats.chord_splits;
            st.pinched_faces = 0;
            const auto& cl = collapsed;
            // Each coarse cone's vertex, chosen for its rim (fit_leaf_cone.h).
            std::vector<std::uint32_t> rim_begin(tree.leaf_count() + 1, 0);
            for (const auto& r : cl.rim) ++rim_begin[r[0] + 1];
            for (std::size_t l = 0; l < tree.leaf_count(); ++l)
                rim_begin[l + 1] += rim_begin[l];
            const double fit_depth = std::max(detail::kConeMinDepth, 2.0 * margin);
            std::vector<std::uint8_t> refit(coarse.size(), 0);
            parallel_for(params.policy, coarse.size(), kLeafGrain,
                         [&](std::size_t b, std::size_t e) {
                std::vector<detail::ConeChord> chords;
                for (std::size_t k = b; k < e; ++k) {
                    const std::uint32_t l = coarse[k].leaf;
                    chords.clear();
                    for (std::uint32_t i = rim_begin[l]; i < rim_begin[l + 1]; ++i)
                        chords.push_back(detail::cone_chord(emb.mesh.points_world[cl.rim[i][1]],
                                                            emb.mesh.points_world[cl.rim[i][2]]));
                    const FitLeafConeResult f = fit_leaf_cone(
                        placer.grid(), tree.leaves()[l], depth, chords,
                        coarse[k].position_index, coarse[k].normal_world,
                        {.isovalue = params.isovalue, .min_depth = fit_depth});
                    coarse[k].apex_index = f.apex_index;
                    refit[k] = f.moved;
                }
            });
            st.cone_refits = std::size_t(std::count(refit.begin(), refit.end(), 1));
            const auto pos = [&](std::uint32_t x) {
                return embedded_position_of(coarse, x);
            };
            // Leaves to split: unembedded cones (split until none is left)
            // and folds (up to the round limit).
            std::vector<std::uint8_t> bad(coarse.size(), 0), folded(coarse.size(), 0);
            for (std::uint32_t l : cl.bad_leaves)
                if (coarse_of_leaf[l] != kNoLeaf) bad[coarse_of_leaf[l]] = 1;
            for (std::size_t k = 0; k < coarse.size(); ++k) {
                const CellKey key = tree.leaves()[coarse[k].leaf];
                const IndexXyz m = octree::min_corner_finest(key, depth);
                const double size = double(octree::size_finest(key, depth));
                const Eigen::Vector3d p = detail::rounded_to_float32(
                    placer.grid().to_world(coarse[k].apex_index));
                const Eigen::Vector3d q = placer.grid().to_index(p);
                for (int a = 0; a < 3; ++a) {
                    const double lo = double(m[std::size_t(a)]);
                    if (!(q[a] > lo + margin && q[a] < lo + size - margin))
                        bad[k] = 1;
                }
            }
            const auto check = [&](const std::uint32_t* f, int n) {
                const Eigen::Vector3d area = face_area(f, n, pos);
                for (int i = 0; i < n; ++i) {
                    const std::uint32_t l = cl.leaf_of[f[i]];
                    if (l == kNoCollapseLeaf || cl.leaf_vertex[l] != f[i]) continue;
                    const std::uint32_t k = coarse_of_leaf[l];
                    if (!(area.dot(coarse[k].normal_world) > 0)) folded[k] = 1;
                }
            };
            for (const auto& f : cl.triangles) check(f.data(), 3);
            for (const auto& f : cl.quads) check(f.data(), 4);
            const bool last_fold_round = round + 1 >= kMaxRounds;
            folded_leaves.clear();
            placed_keys.resize(coarse.size());
            std::size_t n_bad = 0, n_folded = 0;
            for (std::size_t k = 0; k < coarse.size(); ++k) {
                placed_keys[k] = tree.leaves()[coarse[k].leaf];
                n_bad += bad[k];
                n_folded += folded[k] && !bad[k];
                if (bad[k] || (folded[k] && !last_fold_round))
                    folded_leaves.push_back(placed_keys[k]);
            }
            placed = std::move(coarse);
            st.seconds.connect += detail::seconds_since(t);
            t = Clock::now();
            if (folded_leaves.empty()) {
                st.folded_leaves = n_folded;
                st.rounds = round + 1;
                break;
            }
            st.refined_unembedded += n_bad;
            if (!last_fold_round) st.refined_folds += n_folded;
            continue;
        }

        // Fine vertex → leaf → output representative.
        parallel_for(params.policy, nv, kVertexGrain,
                     [&](std::size_t b, std::size_t e) {
            for (std::size_t v = b; v < e; ++v) {
                rep[v] = std::uint32_t(v);
                leaf_of[v] = kNoLeaf;
                const std::uint32_t c = surface.vertex_cell[v];
                if (c == kNoFineCell) continue;
                const FineCell& cell = surface.cells[c];
                const auto leaf = tree.find_leaf({cell.x, cell.y, cell.z});
                leaf_of[v] = leaf->index;
                const std::uint32_t k = coarse_of_leaf[leaf->index];
                if (k != kNoLeaf) rep[v] = coarse[k].representative;
            }
        });
        const auto position = [&](std::uint32_t x) {
            return position_of(coarse, x);
        };

        // Faces with their vertices replaced; a polygon keeps its vertices
        // in order with runs of one vertex merged (cyclically).
        tris.clear();
        quads.clear();
        st.collapsed_faces = st.pinched_faces = 0;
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
        for (const auto& f : fine.mesh.triangles) emit(f.data(), 3);
        for (const auto& f : fine.mesh.quads) emit(f.data(), 4);

        // Folds: a face around a coarse vertex facing against the leaf's
        // surface normal. Such leaves are split in the next round.
        std::vector<std::uint8_t> folded(coarse.size(), 0);
        const auto check = [&](const std::uint32_t* f, int n) {
            const Eigen::Vector3d area = face_area(f, n, position);
            for (int i = 0; i < n; ++i) {
                if (leaf_of[f[i]] == kNoLeaf) continue;
                const std::uint32_t k = coarse_of_leaf[leaf_of[f[i]]];
                if (k != kNoLeaf && !(area.dot(coarse[k].normal_world) > 0))
                    folded[k] = 1;
            }
        };
        for (const auto& f : tris) check(f.data(), 3);
        for (const auto& f : quads) check(f.data(), 4);
        folded_leaves.clear();
        placed_keys.resize(coarse.size());
        for (std::size_t k = 0; k < coarse.size(); ++k) {
            placed_keys[k] = tree.leaves()[coarse[k].leaf];
            if (folded[k]) folded_leaves.push_back(placed_keys[k]);
        }
        placed = std::move(coarse);
        const std::size_t n_folded = folded_leaves.size();
        st.seconds.connect += detail::seconds_since(t);
        t = Clock::now();
        if (n_folded == 0 || round + 1 == kMaxRounds) {
            st.folded_leaves = n_folded;
            st.rounds = round + 1;
            break;
        }
        st.refined_folds += n_folded;
    }

    AdaptiveContourResult out{{}, std::move(st), std::move(built->tree),
                              surface.lo, {}};
    // The output needs only the fine points and the last round's leaves:
    // the index and the fine faces go before it is assembled, where the
    // peak would otherwise be (docs/performance.md, "Memory").
    // (Move-assigning empties frees; `= {}` would keep the capacity.)
    surface = FineSurface();
    fine.mesh.quads = decltype(fine.mesh.quads)();
    fine.mesh.triangles = decltype(fine.mesh.triangles)();
    if (params.embedded) {
        const auto& cl = collapsed;
        assemble(
            std::move(collapsed.triangles), std::move(collapsed.quads),
            emb.mesh.points_world.size(),
            [&](std::uint32_t v) { return embedded_position_of(placed, v); },
            [&](std::uint32_t v) {
                return cl.leaf_of[v] == kNoCollapseLeaf ? kNoLeaf : cl.leaf_of[v];
            },
            params, out);
    } else {
        assemble(
            std::move(tris), std::move(quads), nv,
            [&](std::uint32_t v) { return position_of(placed, v); },
            [&](std::uint32_t v) { return leaf_of[v]; }, params, out);
    }
    out.stats.seconds.connect += detail::seconds_since(t);
    return out;
}

}  // namespace isoray
