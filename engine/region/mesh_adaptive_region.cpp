#include "engine/region/mesh_adaptive_region.h"

#include <algorithm>
#include <bit>
#include <limits>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <mutex>
#include <stdexcept>
#include <utility>
#include <vector>

#include "engine/adaptive/collapse_embedded.h"
#include "engine/adaptive/collapse_fine_faces.h"
#include "engine/adaptive/index_fine_surface.h"
#include "engine/adaptive/place_leaf_vertices.h"
#include "engine/detail/stopwatch.h"
#include "engine/mesh/compact_vertices.h"
#include "engine/mesh/split_quads.h"
#include "engine/region/detail/brick_fine.h"
#include "engine/region/detail/region_copy.h"
#include "octree/subdivide.h"

namespace isoray {
namespace detail {
namespace {

using octree::CellKey;

// The octree over a copy's cells whose leaves holding surface are the
// given coarse leaves and finest cells: a cell is split iff it holds a
// surface cell (a Morton code of `codes`, sorted) and is not a coarse leaf.
octree::Octree forest_tree(const octree::RootBox& box, const std::vector<std::uint64_t>& codes,
                           const std::vector<std::pair<std::uint64_t, int>>& coarse,
                           ExecutionPolicy policy) {
    octree::SubdivideParams sp;
    sp.dims_finest = box.dims_finest;
    sp.policy = policy;
    const int depth = box.depth;
    auto sub = octree::subdivide(sp, [&](const CellKey& key) {
        const std::uint64_t c0 = octree::finest_code(key, depth);
        const std::uint64_t c1 = c0 + octree::finest_cell_count(key, depth);
        const auto it = std::lower_bound(codes.begin(), codes.end(), c0);
        if (it == codes.end() || *it >= c1) return false;
        return !std::binary_search(coarse.begin(), coarse.end(),
                                   std::pair<std::uint64_t, int>{c0, int(key.level)});
    });
    return std::move(sub.tree);
}

}  // namespace

RegionMesh collapse_region(const SampleSource& source, const CellBox& copy_cells,
                           const CellBox& owned, std::span<const BrickLeaf> leaves,
                           const AdaptiveRegionParams& params,
                           std::optional<double> padding, BrickFine* cached) {
    const VolumeGeometry& g = source.geometry();
    const AdaptiveContourParams& ap = params.adaptive;
    const CellBox grid = cell_grid(g, ap.close_boundary);
    RegionMesh out;
    if (owned.empty()) return out;
    for (int a = 0; a < 3; ++a)
        if ((copy_cells.lo[a] - grid.lo[a]) % kBrickHalo != 0) throw std::logic_error("collapse_region: the copy is not on the block lattice");
    // Without a coarse leaf in the copy the collapse changes nothing: the
    // brick's mesh is the uniform mesh's faces it owns, which the uniform
    // region mesher finds from the brick and one cell around it instead of
    // the whole copy.
    const bool any_coarse = std::any_of(leaves.begin(), leaves.end(), [&](const BrickLeaf& b) {
        return (b.lo.array() >= copy_cells.lo.array()).all() &&
               (b.lo.array() + b.size <= copy_cells.hi.array()).all();
    });
    if (!any_coarse) {
        DualContourParams dp;
        dp.isovalue = ap.isovalue;
        dp.placement = ap.placement;
        dp.faces = FaceKind::Quads;
        dp.close_boundary = ap.close_boundary;
        dp.embedded = ap.embedded;
        dp.policy = ap.policy;
        out = mesh_region(source, owned, dp, padding);
        if (ap.faces == FaceKind::Triangles) split_quads(out.mesh, ap.policy);
        out.stats.triangles = out.mesh.triangles.size();
        out.stats.quads = out.mesh.quads.size();
        return out;
    }
    const CellsCopy copy = read_cells(source, copy_cells, ap.close_boundary, padding);
    out.stats.samples_read = copy.samples.count();
    const VolumeView view = copy.volume.view();
    const ValueRange range = value_range(view);
    if (!(range.min < ap.isovalue && range.max >= ap.isovalue)) return out;

    // The fine mesh, in the grid's frame: its vertices have the same bits
    // in every copy.
    const GridFrame frame = grid_frame(g, grid, copy.samples.lo);
    DualContourParams dp;
    dp.isovalue = ap.isovalue;
    dp.placement = ap.placement;
    dp.faces = FaceKind::Quads;
    dp.close_boundary = false;
    dp.embedded = ap.embedded;
    dp.policy = ap.policy;
    FineMesh computed;
    if (cached != nullptr && !cached->faces) cached->faces = dual_contour_with_cells(view, dp, &frame);
    if (cached == nullptr) computed = dual_contour_with_cells(view, dp, &frame);
    const FineMesh& fine = cached != nullptr ? *cached->faces : computed;

    // The octree over the copy's cells (octree index = cell − copy lo).
    const Eigen::Vector3i n = copy_cells.hi - copy_cells.lo;
    const octree::RootBox box = octree::make_root_box(
        {std::uint32_t(n.x()), std::uint32_t(n.y()), std::uint32_t(n.z())});
    const int depth = box.depth;
    std::vector<std::uint64_t> codes;
    codes.reserve(fine.vertex_cell.size());
    for (const std::int64_t c : fine.vertex_cell) {
        if (c == kNoCell) continue;
        codes.push_back(octree::morton_encode(std::uint32_t(c % n.x()),
                                              std::uint32_t(c / n.x() % n.y()),
                                              std::uint32_t(c / (std::int64_t(n.x()) * n.y()))));
    }
    std::sort(codes.begin(), codes.end());
    codes.erase(std::unique(codes.begin(), codes.end()), codes.end());
    // The coarse leaves inside the copy: (finest code, level), sorted, and
    // their positions in the same order.
    std::vector<std::pair<std::pair<std::uint64_t, int>, Eigen::Vector3d>> inside;
    for (const BrickLeaf& b : leaves) {
        const Eigen::Vector3i lo = b.lo - copy_cells.lo;
        if ((lo.array() < 0).any() || (lo.array() + b.size > n.array()).any()) continue;
        const int level = depth - std::countr_zero(unsigned(b.size));
        const CellKey key{std::uint8_t(level),
                          {std::uint32_t(lo.x() / b.size), std::uint32_t(lo.y() / b.size),
                           std::uint32_t(lo.z() / b.size)}};
        inside.push_back({{octree::finest_code(key, depth), level}, b.position_world});
    }
    std::sort(inside.begin(), inside.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::pair<std::uint64_t, int>> coarse_keys(inside.size());
    for (std::size_t i = 0; i < inside.size(); ++i) coarse_keys[i] = inside[i].first;
    const octree::Octree tree = forest_tree(box, codes, coarse_keys, ap.policy);

    // Per tree leaf: its coarse leaf (index into `inside`), or kNotCoarse.
    std::vector<std::uint32_t> coarse_of_leaf(tree.leaf_count(), kNotCoarse);
    std::size_t found = 0;
    for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
        const CellKey key = tree.leaves()[l];
        const std::pair<std::uint64_t, int> k{octree::finest_code(key, depth), int(key.level)};
        const auto it = std::lower_bound(coarse_keys.begin(), coarse_keys.end(), k);
        if (it == coarse_keys.end() || *it != k) continue;
        const std::uint64_t c1 = k.first + octree::finest_cell_count(key, depth);
        const auto s = std::lower_bound(codes.begin(), codes.end(), k.first);
        if (s == codes.end() || *s >= c1)
            throw std::logic_error("collapse_region: a coarse leaf without surface");
        coarse_of_leaf[l] = std::uint32_t(it - coarse_keys.begin());
        ++found;
    }
    if (found != coarse_keys.size())
        throw std::logic_error("collapse_region: a coarse leaf that is not a leaf");

    // The collapsed faces (fine vertex ids) and where each vertex goes.
    std::vector<std::array<std::uint32_t, 3>> tris;
    std::vector<std::array<std::uint32_t, 4>> quads;
    std::vector<std::int32_t> coarse_at;  // per fine vertex: its coarse leaf, or −1
    const std::size_t nv = fine.mesh.points_world.size();
    coarse_at.assign(nv, -1);
    const VertexKeys keys = key_vertices(fine, copy.samples, grid);
    if (ap.embedded) {
        std::vector<std::uint8_t> is_coarse(tree.leaf_count(), 0);
        for (std::size_t l = 0; l < tree.leaf_count(); ++l)
            is_coarse[l] = coarse_of_leaf[l] != kNotCoarse;
        CollapseEmbeddedResult c = collapse_embedded(tree, fine.mesh, fine.vertex_cell,
                                                     fine.vertex_edge, is_coarse, {ap.policy});
        for (std::size_t l = 0; l < tree.leaf_count(); ++l)
            if (coarse_of_leaf[l] != kNotCoarse)
                coarse_at[c.leaf_vertex[l]] = std::int32_t(coarse_of_leaf[l]);
        for (const std::uint32_t l : c.bad_leaves) {
            const octree::IndexXyz m = octree::min_corner_finest(tree.leaves()[l], depth);
            out.stats.broken_leaves += owned.contains(
                copy_cells.lo + Eigen::Vector3i(int(m[0]), int(m[1]), int(m[2])));
        }
        tris = std::move(c.triangles);
        quads = std::move(c.quads);
    } else {
        const FineSurface surface = index_fine_surface(view, fine, ap.isovalue, false);
        PlaceLeafVerticesResult coarse;
        coarse.coarse_of_leaf.assign(tree.leaf_count(), kNotCoarse);
        for (std::size_t l = 0; l < tree.leaf_count(); ++l) {
            if (coarse_of_leaf[l] == kNotCoarse) continue;
            CoarseLeaf leaf;
            leaf.leaf = std::uint32_t(l);
            const auto [b, e] = surface.cells_in(tree.leaves()[l]);
            leaf.representative = std::numeric_limits<std::uint32_t>::max();
            for (std::size_t q = b; q < e; ++q)
                leaf.representative = std::min(leaf.representative, surface.cells[q].first_vertex);
            coarse_at[leaf.representative] = std::int32_t(coarse_of_leaf[l]);
            coarse.coarse_of_leaf[l] = std::uint32_t(coarse.leaves.size());
            coarse.leaves.push_back(leaf);
        }
        CollapseFineFacesResult c =
            collapse_fine_faces(surface, fine.mesh, tree, coarse, {ap.policy});
        tris = std::move(c.triangles);
        quads = std::move(c.quads);
    }

    // The faces `owned` owns, with the vertices they use.
    const auto keep = [&](auto& faces) {
        std::erase_if(faces, [&](const auto& f) {
            return !owned.contains(keys.owner(f.data(), int(f.size())));
        });
    };
    keep(tris);
    keep(quads);
    const std::vector<std::uint32_t> kept = compact_vertices(nv, tris, quads);
    out.mesh.points_world.reserve(kept.size());
    out.vertex_key.reserve(kept.size());
    for (const std::uint32_t v : kept) {
        out.mesh.points_world.push_back(coarse_at[v] >= 0
                                            ? inside[std::size_t(coarse_at[v])].second
                                            : fine.mesh.points_world[v]);
        out.vertex_key.push_back(keys.key[v]);
    }
    out.mesh.triangles = std::move(tris);
    out.mesh.quads = std::move(quads);
    if (ap.faces == FaceKind::Triangles) split_quads(out.mesh, ap.policy);
    out.stats.vertices = out.mesh.points_world.size();
    out.stats.triangles = out.mesh.triangles.size();
    out.stats.quads = out.mesh.quads.size();
    return out;
}

}  // namespace detail

RegionMesh mesh_region(const SampleSource& source, const CellBox& cells,
                       const AdaptiveRegionParams& params, std::optional<double> padding) {
    const VolumeGeometry& g = source.geometry();
    const bool close = params.adaptive.close_boundary;
    const CellBox grid = cell_grid(g, close);
    detail::check_region("mesh_region", g, grid, cells, params.adaptive.isovalue);
    detail::check_brick_size(params);
    if (cells.empty()) return {};
    const int s = params.brick;
    const Eigen::Vector3i count = brick_count(grid, s);
    // The bricks the box meets, and those one brick around them: their
    // leaves reach into the first ones' halos.
    const Eigen::Vector3i b0 = (cells.lo - grid.lo) / s;
    const Eigen::Vector3i b1 = (cells.hi - grid.lo - Eigen::Vector3i::Ones()) / s;
    const Eigen::Vector3i p0 = (b0.array() - 1).max(0);
    const Eigen::Vector3i p1 = (b1.array() + 1).min(count.array() - 1);
    const Eigen::Vector3i pn = p1 - p0 + Eigen::Vector3i::Ones();
    const auto flat = [&](const Eigen::Vector3i& b) {
        const Eigen::Vector3i x = b - p0;
        return std::size_t((x.z() * pn.y() + x.y()) * pn.x() + x.x());
    };
    const auto unflat = [&](std::size_t i) -> Eigen::Vector3i {
        return Eigen::Vector3i(int(i % std::size_t(pn.x())),
                               int(i / std::size_t(pn.x()) % std::size_t(pn.y())),
                               int(i / (std::size_t(pn.x()) * std::size_t(pn.y())))) +
               p0;
    };
    // The source's range (the default padding) before the bricks read it
    // concurrently.
    if (close && !padding) padding = source.value_range().min;
    AdaptiveRegionParams inner = params;
    if (params.adaptive.policy == ExecutionPolicy::Parallel)
        inner.adaptive.policy = ExecutionPolicy::Sequential;  // parallel over bricks

    std::vector<BrickLeaves> leaves(std::size_t(pn.prod()));
    const Eigen::Vector3i tn = b1 - b0 + Eigen::Vector3i::Ones();
    std::vector<RegionMesh> parts(std::size_t(tn.prod()));
    std::mutex progress_mutex;
    std::size_t steps = 0;
    const auto step_done = [&] {
        if (!params.progress) return;
        const std::lock_guard lock(progress_mutex);
        params.progress(++steps, leaves.size() + parts.size());
    };
    inner.progress = {};

    detail::Stopwatch clock;
    parallel_for(params.adaptive.policy, leaves.size(), 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            leaves[i] = decide_brick_leaves(source, brick_cells(grid, s, unflat(i)), inner, padding);
            step_done();
        }
    });
    const double leaves_seconds = clock.lap();

    parallel_for(params.adaptive.policy, parts.size(), 1, [&](std::size_t b, std::size_t e) {
        for (std::size_t i = b; i < e; ++i) {
            const Eigen::Vector3i t =
                b0 + Eigen::Vector3i(int(i % std::size_t(tn.x())),
                                     int(i / std::size_t(tn.x()) % std::size_t(tn.y())),
                                     int(i / (std::size_t(tn.x()) * std::size_t(tn.y()))));
            const CellBox brick = brick_cells(grid, s, t);
            const CellBox owned{brick.lo.cwiseMax(cells.lo), brick.hi.cwiseMin(cells.hi)};
            const CellBox copy = brick_copy_cells(grid, brick);
            std::vector<BrickLeaf> near;
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const Eigen::Vector3i nb = t + Eigen::Vector3i(dx, dy, dz);
                        if ((nb.array() < p0.array()).any() || (nb.array() > p1.array()).any())
                            continue;
                        const auto& l = leaves[flat(nb)].leaves;
                        near.insert(near.end(), l.begin(), l.end());
                    }
            parts[i] = detail::collapse_region(source, copy, owned, near, inner, padding);
            step_done();
        }
    });
    const double faces_seconds = clock.lap();
    leaves = std::vector<BrickLeaves>();
#ifdef __GLIBC__
    // The bricks' fine meshes, freed, stay in glibc's arenas (their blocks
    // are below its raised mmap threshold): hand their pages back before
    // the stitch allocates the output, or the peak holds both.
    malloc_trim(0);
#endif
    RegionMesh out = stitch_regions(std::move(parts));
    out.stats.seconds = {leaves_seconds, faces_seconds, clock.lap()};
    return out;
}

}  // namespace isoray
