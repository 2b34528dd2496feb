#pragma once
// Internal to build_octree.cpp: the six split rules of build_octree.h's file
// comment as one predicate object (Refiner), asked of every cell the
// octree subdivision visits, concurrently; it counts which rule split
// each cell.

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "engine/adaptive/build_octree.h"
#include "engine/adaptive/index_fine_surface.h"
#include "engine/detail/union_find.h"
#include "octree/morton.h"

namespace isoray::detail {

using octree::CellKey;
using octree::IndexXyz;

// Per neighbour (dx + 3·dy + 9·dz, each offset + 1) of a cell K: its
// children facing K, as runs [k0, k1) of consecutive child numbers (child k
// has offset bit a of k on axis a), ended by an empty run. A neighbour
// below K on an axis gives its upper children there, one above its lower
// ones; at most 4 runs (a neighbour across x).
using ChildRuns = std::array<std::pair<int, int>, 5>;
constexpr std::array<ChildRuns, 27> kFacingRuns = [] {
    std::array<ChildRuns, 27> t{};
    for (int nb = 0; nb < 27; ++nb) {
        const int d[3] = {nb % 3, nb / 3 % 3, nb / 9};
        const auto facing = [&](int k) {
            for (int a = 0; a < 3; ++a)
                if ((d[a] == 0 && !(k >> a & 1)) || (d[a] == 2 && (k >> a & 1)))
                    return false;
            return true;
        };
        int r = 0;
        for (int k = 0; k < 8; ++k)
            if (facing(k)) {
                if (r > 0 && t[std::size_t(nb)][std::size_t(r - 1)].second == k)
                    ++t[std::size_t(nb)][std::size_t(r - 1)].second;
                else
                    t[std::size_t(nb)][std::size_t(r++)] = {k, k + 1};
            }
    }
    return t;
}();

class Refiner {
public:
    Refiner(const VolumeView& volume, const FineSurface& s,
            const IndexedMesh& mesh, const BuildOctreeParams& p)
        : s_(s), mesh_(mesh), p_(p), sample_(volume, s.lo) {
        for (const CellKey& k : p_.force_split)
            forced_.push_back({octree::finest_code(k, s_.box.depth), k.level});
        std::sort(forced_.begin(), forced_.end());
    }

    bool operator()(const CellKey& key) {
        ++calls_;
        const auto [b, e] = s_.cells_in(key);
        if (b == e) {
            ++empty_;
            return false;
        }
        if (p_.tolerance <= 0) return count(zero_tol_);
        if (p_.max_leaf_cells > 0 &&
            octree::size_finest(key, s_.box.depth) > std::uint32_t(p_.max_leaf_cells))
            return count(too_large_);
        if (!p_.coarsen_box.empty() && !inside_coarsen_box(key))
            return count(outside_box_);
        if (is_forced(key)) return count(forced_count_);
        if (s_.complex_prefix[e] != s_.complex_prefix[b])
            return count(complex_);
        if (!octree::inside_data(key, s_.box)) return count(outside_);
        const int crossing_rule = check_crossings(key);
        if (crossing_rule == 1) return count(edges_);
        if (crossing_rule == 2) return count(faces_);
        if (!is_disk(b, e)) return count(not_disk_);
        if (!is_height_field(key)) return count(not_flat_);
        // A brick (a coarsen box) cannot measure its leaves' final faces on
        // its seams (find_leaves_to_split.h), so it keeps the window bound.
        if (!p_.coarsen_box.empty() && !is_flat(key, 0.5 * p_.tolerance))
            return count(not_flat_);
        return false;
    }

    // Adds this build's rule counts to `st` (a refinement's go onto the
    // counts of the tree it refines).
    void report(BuildOctreeStats& st) const {
        st.predicate_calls += calls_;
        st.empty_cells += empty_;
        st.complex_cells += complex_;
        st.outside_data += outside_;
        st.edge_crossings += edges_;
        st.face_crossings += faces_;
        st.not_disk += not_disk_;
        st.not_flat += not_flat_;
        st.zero_tolerance += zero_tol_;
        st.forced += forced_count_;
        st.too_large += too_large_;
        st.outside_box += outside_box_;
    }

private:
    static bool count(std::atomic<std::size_t>& c) {
        c.fetch_add(1, std::memory_order_relaxed);
        return true;
    }
    bool positive(double v) const { return v >= p_.isovalue; }

    bool inside_coarsen_box(const CellKey& key) const {
        const octree::IndexBox b = octree::box_finest(key, s_.box.depth);
        for (std::size_t a = 0; a < 3; ++a)
            if (b.min[a] < p_.coarsen_box.min[a] || b.max[a] > p_.coarsen_box.max[a])
                return false;
        return true;
    }

    // True iff `key` contains (or is) a cell of force_split.
    bool is_forced(const CellKey& key) const {
        const std::uint64_t c0 = octree::finest_code(key, s_.box.depth);
        const std::uint64_t c1 =
            c0 + octree::finest_cell_count(key, s_.box.depth);
        auto it = std::lower_bound(forced_.begin(), forced_.end(),
                                   std::pair<std::uint64_t, int>{c0, 0});
        for (; it != forced_.end() && it->first < c1; ++it)
            if (it->second >= key.level) return true;
        return false;
    }

    // 0 = fine, 1 = an edge crossed twice or more, 2 = a face with four
    // crossed edges or no crossed edge at all.
    int check_crossings(const CellKey& key) const {
        const int depth = s_.box.depth;
        const IndexXyz m = octree::min_corner_finest(key, depth);
        const long size = long(octree::size_finest(key, depth));
        const VolumeView& v = sample_.view;
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
            const long i0 = long(m[std::size_t(a)]) + s_.lo;
            inside = inside && i0 >= 0 && i0 + size < v.dims()[a];
        }
        if (!inside)
            return crossing_rule(m, size, [&](const long* p, int a) {
                long q[3] = {p[0], p[1], p[2]};
                int changes = 0;
                bool prev = positive(sample_(q[0], q[1], q[2]));
                for (long t = 1; t <= size; ++t) {
                    ++q[a];
                    const bool cur = positive(sample_(q[0], q[1], q[2]));
                    changes += cur != prev;
                    prev = cur;
                }
                return changes;
            });
        // All of K's samples are in the volume (the usual case): walk the
        // typed samples directly, not through the bounds-checked sampler.
        return dispatch_dtype(v.dtype, [&](auto tag) {
            using T = decltype(tag);
            const T* data = reinterpret_cast<const T*>(v.data);
            const std::ptrdiff_t stride[3] = {
                1, std::ptrdiff_t(v.dims().x()),
                std::ptrdiff_t(v.dims().x()) * v.dims().y()};
            return crossing_rule(m, size, [&](const long* p, int a) {
                const T* at = data + std::ptrdiff_t(v.index(
                                         int(p[0] + s_.lo), int(p[1] + s_.lo),
                                         int(p[2] + s_.lo)));
                int changes = 0;
                bool prev = positive(double(*at));
                for (long t = 1; t <= size; ++t) {
                    at += stride[a];
                    const bool cur = positive(double(*at));
                    changes += cur != prev;
                    prev = cur;
                }
                return changes;
            });
        });
    }

    // check_crossings over the edges of the cell of `size` at `m`;
    // changes(p, a) is the number of sign changes along the edge from grid
    // point p in direction a.
    template <class Changes>
    static int crossing_rule(const IndexXyz& m, long size, Changes&& changes) {
        bool crossed[12] = {};
        bool any = false;
        for (int edge = 0; edge < 12; ++edge) {
            const int a = edge / 4, ob = edge & 1, oc = (edge >> 1) & 1;
            long p[3] = {long(m[0]), long(m[1]), long(m[2])};
            p[(a + 1) % 3] += ob * size;
            p[(a + 2) % 3] += oc * size;
            const int n = changes(p, a);
            if (n > 1) return 1;
            crossed[edge] = n == 1;
            any = any || crossed[edge];
        }
        if (!any) return 2;
        for (int axis = 0; axis < 3; ++axis)
            for (int side = 0; side < 2; ++side) {
                int n = 0;
                for (int edge = 0; edge < 12; ++edge) {
                    const int a = edge / 4, ob = edge & 1, oc = (edge >> 1) & 1;
                    if ((axis == (a + 1) % 3 && ob == side) ||
                        (axis == (a + 2) % 3 && oc == side))
                        n += crossed[edge];
                }
                if (n > 2) return 2;
            }
        return 0;
    }

    // Rule 5 on the fine mesh; every cell in [b, e) is simple (one vertex,
    // plain quads only).
    bool is_disk(std::size_t b, std::size_t e) const {
        const std::size_t nt = mesh_.triangles.size();
        // [b, e) are exactly the cells with codes inside K, so a vertex is
        // in K iff its cell index is (kNoFineCell is outside any range).
        const auto local = [&](std::uint32_t v) -> long {
            const std::size_t c = s_.vertex_cell[v];
            return c >= b && c < e ? long(c - b) : -1;
        };
        // Union-find over the cells of K; per thread and reused (the
        // predicate runs concurrently, mostly on a few dozen cells).
        thread_local detail::UnionFind sets;
        sets.reset(e - b);
        long crossings = 0, arcs = 0;
        std::uint32_t neighbours[16];
        for (std::size_t c = b; c < e; ++c) {
            const std::uint32_t u = s_.cells[c].first_vertex;
            int nn = 0;
            for (std::uint32_t i = s_.face_offset[u]; i < s_.face_offset[u + 1];
                 ++i) {
                const auto& q = mesh_.quads[s_.faces[i] - nt];
                int at = 0;
                while (q[std::size_t(at)] != u) ++at;
                // The quad is counted by its first vertex inside K.
                bool first = true;
                for (int k = 0; k < at; ++k)
                    if (local(q[std::size_t(k)]) >= 0) first = false;
                crossings += first;
                for (int d : {1, 3}) {
                    const std::uint32_t w = q[std::size_t((at + d) % 4)];
                    if (std::find(neighbours, neighbours + nn, w) ==
                            neighbours + nn &&
                        nn < 16)
                        neighbours[nn++] = w;
                }
            }
            for (int i = 0; i < nn; ++i) {
                const long wl = local(neighbours[i]);
                if (wl < 0) {
                    ++arcs;
                } else if (neighbours[i] > u) {
                    ++arcs;
                    sets.unite(std::uint32_t(c - b), std::uint32_t(wl));
                }
            }
        }
        for (std::size_t i = 0; i < e - b; ++i)
            if (sets.find(std::uint32_t(i)) != 0) return false;
        const long disks = long(e - b);
        return crossings - arcs + disks == 1;
    }

    // Index ranges [begin, end) of s_.cells; a window has at most 43 (see
    // gather_window).
    static constexpr std::size_t kMaxRanges = 64;
    using Ranges = std::array<std::pair<std::size_t, std::size_t>, kMaxRanges>;

    // Rule 6: whether the fine faces of K's own cells are a height field
    // over one direction: none faces against their summed normal.
    // Otherwise a thin needle or two folds could hide from the distance test
    // of find_leaves_to_split, which measures distances, not directions.
    // K's own cells suffice: each neighbour answers for its own, and a
    // wider window only splits more (docs/adaptive.md). Normals are summed
    // in cell order (cells, their vertices, each vertex's faces).
    bool is_height_field(const CellKey& key) const {
        Ranges window;
        window[0] = s_.cells_in(key);
        const std::size_t nr = 1;
        Eigen::Vector3d up = Eigen::Vector3d::Zero();
        for_each_face_area(window, nr, [&](const Eigen::Vector3d& n) {
            up += n;
            return true;
        });
        return for_each_face_area(window, nr, [&](const Eigen::Vector3d& n) {
            return n.dot(up) > 0;
        });
    }

    // Rule 6 for bricks: also, no exact surface point in the window lies
    // farther than `bound` (voxels) from their least-squares plane.
    bool is_flat(const CellKey& key, double bound) const {
        Ranges window;
        const std::size_t nr = gather_window(key, window);
        // Fine vertices and grid-edge crossings: together they see bumps
        // between cell centres (e.g. the closing wall in the padding, 0.1
        // voxel high on Marschner–Lobb, which the vertices alone miss). The
        // window's cell ranges are runs of s_.points.
        PointRuns runs;
        std::size_t count = 0;
        for (std::size_t r = 0; r < nr; ++r) {
            runs[r] = {s_.points.data() + s_.point_offset[window[r].first],
                       s_.points.data() + s_.point_offset[window[r].second]};
            count += std::size_t(runs[r].second - runs[r].first);
        }
        return count < 4 || near_plane(runs, nr, count, bound);
    }

    // Runs [begin, end) of s_.points, one per range of a Ranges.
    using PointRuns =
        std::array<std::pair<const Eigen::Vector3d*, const Eigen::Vector3d*>,
                   kMaxRanges>;

    // Whether every point of the first `nr` runs (`count` ≥ 4 in all) lies
    // within `bound` (voxels) of their least-squares plane.
    static bool near_plane(const PointRuns& runs, std::size_t nr,
                           std::size_t count, double bound) {
        const auto for_each_point = [&](auto&& f) {
            for (std::size_t r = 0; r < nr; ++r)
                for (const Eigen::Vector3d* q = runs[r].first;
                     q != runs[r].second; ++q)
                    if (!f(*q)) return false;
            return true;
        };
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        for_each_point([&](const Eigen::Vector3d& q) {
            sum += q;
            return true;
        });
        const Eigen::Vector3d mean = sum / double(count);
        // The lower triangle (what the solver reads) and its mirror: each
        // entry the same products summed in the same order as the full
        // outer product would give.
        double c00 = 0, c10 = 0, c20 = 0, c11 = 0, c21 = 0, c22 = 0;
        for_each_point([&](const Eigen::Vector3d& q) {
            const Eigen::Vector3d d = q - mean;
            c00 += d[0] * d[0];
            c10 += d[1] * d[0];
            c20 += d[2] * d[0];
            c11 += d[1] * d[1];
            c21 += d[2] * d[1];
            c22 += d[2] * d[2];
            return true;
        });
        Eigen::Matrix3d cov;
        cov << c00, c10, c20, c10, c11, c21, c20, c21, c22;
        const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
        const Eigen::Vector3d normal = eig.eigenvectors().col(0);
        // Most windows tested are not flat (gen:gyroid:128 at tolerance 0.5:
        // 76 k of 92 k), so the scan stops at the first point too far.
        return for_each_point([&](const Eigen::Vector3d& q) {
            return std::abs(normal.dot(q - mean)) <= bound;
        });
    }

    // Calls f(area vector) for every face around every vertex of the cells
    // of `window`, in order, while it returns true; false iff it did not.
    template <class F>
    bool for_each_face_area(const Ranges& window, std::size_t nr,
                            F&& f) const {
        for (std::size_t r = 0; r < nr; ++r)
            for (std::size_t c = window[r].first; c < window[r].second; ++c) {
                const FineCell& cell = s_.cells[c];
                const std::uint32_t v1 = cell.first_vertex + cell.vertex_count;
                for (std::uint32_t i = s_.face_offset[cell.first_vertex];
                     i < s_.face_offset[v1]; ++i)
                    if (!f(s_.face_area[s_.faces[i]])) return false;
            }
        return true;
    }

    // The fine cells within half K's size of K, at least one cell, as
    // ranges of s_.cells into `window`; returns their count. Order: K's
    // 27-neighbourhood in z, y, x order, each neighbour's cells in code
    // order. Half K's size reaches the fine faces of the neighbours' halves
    // that K's vertex and theirs share faces with. K is coarser than
    // the finest level (subdivide asks only those), so half K's size is one
    // child of a neighbour: the children facing K, whose codes are runs of
    // the neighbour's (1 for K, 1, 2 or 4 for a face neighbour, 1 or 2 for
    // an edge one, 1 for a corner one: at most 43).
    std::size_t gather_window(const CellKey& key, Ranges& window) const {
        const int depth = s_.box.depth;
        const long side = 1L << key.level;
        const int shift = 3 * (depth - key.level);
        const std::uint64_t n = std::uint64_t{1} << shift;
        // Spread coordinates of the neighbours, per axis and offset −1, 0, 1
        // (valid[a][d] false outside the root).
        std::uint64_t spread[3][3] = {};
        bool valid[3][3] = {};
        for (int a = 0; a < 3; ++a)
            for (int d = 0; d < 3; ++d) {
                const long x = long(key.ijk[std::size_t(a)]) + d - 1;
                valid[a][d] = x >= 0 && x < side;
                if (valid[a][d])
                    spread[a][d] = octree::spread_bits3(std::uint64_t(x)) << a;
            }
        std::size_t nr = 0;
        for (int dz = 0; dz < 3; ++dz)
            for (int dy = 0; dy < 3; ++dy)
                for (int dx = 0; dx < 3; ++dx) {
                    if (!valid[0][dx] || !valid[1][dy] || !valid[2][dz])
                        continue;
                    const std::uint64_t c0 =
                        (spread[0][dx] | spread[1][dy] | spread[2][dz]) << shift;
                    const auto whole = s_.cells_in_codes(c0, c0 + n);
                    if (key.level >= depth) {
                        window[nr++] = whole;
                        continue;
                    }
                    if (whole.first == whole.second) continue;
                    // The runs of children facing K, searched within the
                    // neighbour's (mostly a few dozen) cells.
                    const auto& runs = kFacingRuns[std::size_t(dx + 3 * dy + 9 * dz)];
                    for (const auto& [k0, k1] : runs) {
                        if (k0 == k1) break;
                        const auto at = [&](int k) {
                            if (k == 0) return whole.first;
                            if (k == 8) return whole.second;
                            return s_.lower_bound_in(
                                whole.first, whole.second,
                                c0 + std::uint64_t(k) * (n / 8));
                        };
                        window[nr++] = {at(k0), at(k1)};
                    }
                }
        return nr;
    }

    const FineSurface& s_;
    const IndexedMesh& mesh_;
    BuildOctreeParams p_;
    OctreeGridSampler sample_;
    std::atomic<std::size_t> calls_{0}, empty_{0}, complex_{0}, outside_{0},
        edges_{0}, faces_{0}, not_disk_{0}, not_flat_{0}, zero_tol_{0},
        forced_count_{0}, too_large_{0}, outside_box_{0};
    std::vector<std::pair<std::uint64_t, int>> forced_;  // (code, level)
};

}  // namespace isoray::detail
