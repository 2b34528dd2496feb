#pragma once
// Internal to the uniform mesher (engine/uniform/*.cpp): the Mesher class
// that runs dual_contour's steps (dual_contour.h numbers them), one source
// file per step, and what the passes share: the active-cell
// record, the cube tables they index, the padded sampler, the workspace's
// buffers. Not installed for users; tests include it only through the
// stage headers.


#include "engine/uniform/dual_contour.h"
#include "engine/uniform/detail/fine_mesh.h"
#include "engine/volume/padded_sampler.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <memory>
#include <numbers>
#include <span>
#include <stdexcept>
#include <vector>
#include <string>
#include <type_traits>
#include <utility>

#include "engine/cell/classify_cell.h"
#include "engine/detail/deferred.h"
#include "engine/detail/cone_score.h"
#include "engine/detail/huge_pages.h"
#include "engine/detail/sample_sign.h"
#include "engine/detail/tie_depth.h"
#include "engine/exceptions.h"
#include "engine/uniform/place_cell_vertices.h"
#include "engine/uniform/plan_cell_vertices.h"
#include "engine/cell/solve_cubic.h"
#include "engine/mesh/split_quads.h"
#include "engine/mesh/triangles_intersect.h"


namespace isoray::detail {


// Cells per block edge of DualContourStats' block census.
constexpr long kBlock = 8;
// Active cells handed to one task: enough fill work per task (a few
// hundred cells) to dwarf TBB's scheduling cost per task.
constexpr std::size_t kCellGrain = 256;
// Sample or cell rows (or blocks) handed to one task in the sweeps.
constexpr std::size_t kRowGrain = 16;

struct CellGrid {
    long lo = 0;                  // first cell coordinate (-1 when padded)
    long ncx = 0, ncy = 0, ncz = 0;  // cells per axis
    bool contains(long i, long j, long k) const {
        return i >= lo && j >= lo && k >= lo && i < lo + ncx &&
               j < lo + ncy && k < lo + ncz;
    }
    std::size_t row(long j, long k) const {
        return std::size_t((k - lo) * ncy + (j - lo));
    }
};

// What the face passes need of a cell once it is classified and placed, so
// that they never classify it again: signs, cut edges, the cell's vertex of
// each cut edge, and its contour segments face by face.
// No default member initialisers: the list is allocated uninitialised
// (DefaultInit) and every field is written by the pass that owns it.
// Packed to 40 bytes: on a 256³ gyroid the list holds 1.3 M cells and is the
// largest allocation after the volume.
struct ActiveCell {
    std::int32_t i, j, k;  // cell coordinates (corner V0); find_active_cells
    std::uint32_t first_vertex;  // plan_cells
    // summarize, in plan_cells: local vertex of cut edge e in bits
    // [5e, 5e + 5) (one word: a shift per look-up, no e / 6, e mod 6).
    std::uint64_t edge_vertex_bits;
    // count_faces; relative to the chunk's first triangle and quad (a chunk
    // of kCellGrain cells owns far fewer than 2^16 of each).
    std::uint16_t first_triangle;
    std::uint16_t first_quad;
    // The rest: summarize, in plan_cells.
    std::uint8_t vertex_count;
    std::uint8_t inner_count;  // inner triangles of split components
    cube::SignCase sign_case;
    // kQuietHighFaces: this cell and its active neighbours across its high
    // faces have one vertex each, so the contour segments on those faces
    // close no fill polygon (both ends of every segment map to the same two
    // vertices); plan_cells.
    std::uint8_t flags;
    // Contour segments grouped by face (ascending), within a face in loop
    // order: 4 bits each, the positions (0–3 in cube::face_edges(f)) of the
    // cut edges e0 → e1 it joins as the loop runs; 2 bits per face of
    // segment_counts give how many (≤ 2).
    std::uint16_t segment_counts;
    std::array<std::uint8_t, 6> segment_bits;
    int segments_on(int f) const { return (segment_counts >> (2 * f)) & 3; }
    int edge_vertex(int e) const {
        return int(edge_vertex_bits >> (5 * e)) & 31;
    }
    // Segment n of the list: its two edges' positions on their face.
    std::array<int, 2> segment(int n) const {
        const int b = segment_bits[std::size_t(n / 2)] >> (4 * (n % 2));
        return {b & 3, (b >> 2) & 3};
    }
};
inline constexpr std::uint8_t kQuietHighFaces = 1;
static_assert(std::is_trivially_default_constructible_v<ActiveCell>);
static_assert(sizeof(ActiveCell) == 40);
static_assert(kMaxCellVertices <= 32);  // 5 bits per edge_vertex entry

// Cut edges of each sign case (bit e: edge e's corners differ).
constexpr std::array<std::uint16_t, 256> build_cut_edges() {
    std::array<std::uint16_t, 256> out{};
    for (int c = 0; c < 256; ++c)
        for (int e = 0; e < 12; ++e)
            if (((c >> cube::kEdgeCorners[std::size_t(e)][0]) & 1) !=
                ((c >> cube::kEdgeCorners[std::size_t(e)][1]) & 1))
                out[std::size_t(c)] |= std::uint16_t(1u << e);
    return out;
}
constexpr auto kCutEdges = build_cut_edges();

// An allocator whose value-less construct() default-initialises, so that
// resize() of a vector of trivial elements leaves them unwritten: the
// parallel pass that fills them then also takes the page faults.
template <class T>
struct DefaultInit : std::allocator<T> {
    template <class U>
    struct rebind {
        using other = DefaultInit<U>;
    };
    DefaultInit() = default;
    template <class U>
    DefaultInit(const DefaultInit<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... A>
    void construct(U* p, A&&... a) {
        ::new (static_cast<void*>(p)) U(std::forward<A>(a)...);
    }
};

// Per chunk of kCellGrain active cells: its counts and offsets into the
// mesh, so that the passes scan per chunk (a few thousand entries) rather
// than over every cell.
struct ChunkOffsets {
    std::size_t vertices = 0, triangles = 0, quads = 0;
    std::size_t first_vertex = 0, first_triangle = 0, first_quad = 0;
    bool has_several_vertex_cells = false;
};

// Embedded meshes: the face a diamond quad lies across (the high face
// along `axis` of cell (i, j, k)), and whether it must split along its
// chord (the face holds two contour segments, or a cell on it has several
// vertices, whose cones are checked in that cell).
struct Diamond {
    std::int32_t i, j, k;
    std::uint8_t axis;
    bool chord_only;
};

// `to` takes `from`'s buffer, emptied: its capacity, not its elements.
template <class Vector>
inline void move_emptied(Vector& to, Vector& from) {
    to = std::exchange(from, Vector());
    to.clear();
}

// Bytes of capacity of `v`.
template <class Vector>
inline std::size_t capacity_bytes_of(const Vector& v) {
    return v.capacity() * sizeof(typename Vector::value_type);
}


}  // namespace isoray::detail

namespace isoray {


// Every buffer of the mesher that grows with its input, kept emptied
// between calls (see DualContourWorkspace).
struct DualContourWorkspace::Buffers {
    std::vector<std::uint64_t> sign_bits, active_bits, boundary_keys;
    std::vector<std::size_t> row_offset;
    std::vector<detail::ActiveCell, detail::DefaultInit<detail::ActiveCell>> cells;
    std::vector<detail::ChunkOffsets> chunks;
    // Per chunk; the inner vectors keep their capacity too.
    std::vector<std::vector<CellTopology>> kept_topology;
    std::vector<std::uint8_t> suspect;
    // For the next result: the recycled ones' buffers, and the quad
    // split's input (triangle mode).
    std::vector<std::int64_t> vertex_cell;
    std::vector<Eigen::Vector3d> points;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<std::array<std::uint32_t, 4>> quads;

    std::size_t bytes() const {
        return detail::capacity_bytes_of(sign_bits) + detail::capacity_bytes_of(active_bits) +
               detail::capacity_bytes_of(boundary_keys) +
               detail::capacity_bytes_of(row_offset) + detail::capacity_bytes_of(cells) +
               detail::capacity_bytes_of(chunks) + kept_topology_bytes() +
               detail::capacity_bytes_of(suspect) +
               detail::capacity_bytes_of(vertex_cell) + detail::capacity_bytes_of(points) +
               detail::capacity_bytes_of(triangles) + detail::capacity_bytes_of(quads);
    }
    std::size_t kept_topology_bytes() const {
        std::size_t n = detail::capacity_bytes_of(kept_topology);
        for (const auto& v : kept_topology) n += detail::capacity_bytes_of(v);
        return n;
    }
};

}  // namespace isoray

namespace isoray::detail {


// A buffer the mesher is done with: back to the workspace's slot (emptied)
// when there is one, else freed. (Move-assigning empties frees; `= {}`
// would keep the capacity.)
template <class Vector>
inline void put_back(Vector& v, Vector* slot) {
    if (slot)
        move_emptied(*slot, v);
    else
        v = Vector();
}

// C-local edge on face f (of C) → the same grid edge in the neighbour
// across f.
constexpr std::array<std::array<std::int8_t, 12>, 6> build_across_edge() {
    std::array<std::array<std::int8_t, 12>, 6> out{};
    for (int f = 0; f < 6; ++f) {
        const int axis = f / 2;
        for (int e = 0; e < 12; ++e) {
            int c[2] = {cube::kEdgeCorners[e][0], cube::kEdgeCorners[e][1]};
            int moved[2] = {-1, -1};
            bool on_face = true;
            for (int s = 0; s < 2; ++s) {
                auto o = cube::kCornerOffset[c[s]];
                if (o[axis] != f % 2) on_face = false;
                o[axis] = 1 - o[axis];
                moved[s] = cube::corner_at(o[0], o[1], o[2]);
            }
            out[f][e] = on_face ? std::int8_t(cube::edge_between(moved[0],
                                                                 moved[1]))
                                : std::int8_t(-1);
        }
    }
    return out;
}
constexpr auto kAcrossEdge = build_across_edge();

// The ring of four cells around the grid edge that is local edge e of a
// cell: offset of ring cell r from that cell, and r's local id of the edge.
struct EdgeRing {
    std::array<std::array<int, 3>, 4> offset{};
    std::array<std::int8_t, 4> local_edge{};
    int self = 0;  // ring index of the cell itself
};
constexpr std::array<EdgeRing, 12> build_edge_rings() {
    std::array<EdgeRing, 12> out{};
    constexpr int kRing[4][2] = {{-1, -1}, {0, -1}, {0, 0}, {-1, 0}};
    for (int e = 0; e < 12; ++e) {
        const int a = cube::kEdgeAxis[e], b = (a + 1) % 3, c = (a + 2) % 3;
        const auto& low = cube::kCornerOffset[cube::kEdgeCorners[e][0]];
        // Edge line position relative to the cell's origin, along b and c.
        const int eb = low[b], ec = low[c];
        for (int r = 0; r < 4; ++r) {
            // Ring cell r sits at (edge line + kRing[r]); this cell sits at
            // (edge line − (eb, ec)).
            std::array<int, 3> off{0, 0, 0};
            off[b] = kRing[r][0] + eb;
            off[c] = kRing[r][1] + ec;
            out[e].offset[r] = off;
            if (off[b] == 0 && off[c] == 0) out[e].self = r;
            std::array<int, 3> p0{}, p1{};
            p0[a] = 0;
            p1[a] = 1;
            p0[b] = p1[b] = -kRing[r][0];
            p0[c] = p1[c] = -kRing[r][1];
            out[e].local_edge[r] = std::int8_t(cube::edge_between(
                cube::corner_at(p0[0], p0[1], p0[2]),
                cube::corner_at(p1[0], p1[1], p1[2])));
        }
    }
    return out;
}
constexpr auto kEdgeRings = build_edge_rings();

// The cell's edges whose quad it owns when all four ring cells exist (it is
// ring cell 2, the one at the edge's high side in both other axes: the
// three edges at V0).
constexpr std::uint16_t build_owned_edges() {
    std::uint16_t mask = 0;
    for (int e = 0; e < 12; ++e)
        if (kEdgeRings[std::size_t(e)].self == 2) mask |= std::uint16_t(1u << e);
    return mask;
}
constexpr std::uint16_t kOwnedEdges = build_owned_edges();
static_assert(std::popcount(unsigned(kOwnedEdges)) == 3);

// Per sign case, how many of the owned edges are cut (an interior cell's
// quads; a table: std::popcount is a library call without -mpopcnt).
constexpr std::array<std::uint8_t, 256> build_owned_cut_edge_count() {
    std::array<std::uint8_t, 256> out{};
    for (int c = 0; c < 256; ++c)
        out[std::size_t(c)] = std::uint8_t(
            std::popcount(unsigned(kCutEdges[std::size_t(c)] & kOwnedEdges)));
    return out;
}
constexpr auto kOwnedCutEdgeCount = build_owned_cut_edge_count();

// Vertices of two cells can share a world position only where both lie on
// the cells' common boundary, up to the rounding of cell index + local
// position and of the index → world map (~1e-10 cell units for indices
// below 2^20, as for kMinSeparation): a vertex deeper than this (cell
// units, 10⁴ times that) is never a weld candidate.
constexpr double kWeldDepth = 1e-6;

struct Stats {
    std::size_t tunnel_cells = 0, split_components = 0, inner_triangles = 0,
                fill_polygons = 0, attachment_fallbacks = 0,
                placement_fallbacks = 0, inconsistent_loops = 0,
                tie_vertices = 0, shallow_tie_vertices = 0,
                edge_points = 0, tangled_pillows = 0, tangled_pillows_left = 0,
                cone_refits = 0;
    Stats& operator+=(const Stats& o) {
        tunnel_cells += o.tunnel_cells;
        split_components += o.split_components;
        inner_triangles += o.inner_triangles;
        fill_polygons += o.fill_polygons;
        attachment_fallbacks += o.attachment_fallbacks;
        placement_fallbacks += o.placement_fallbacks;
        inconsistent_loops += o.inconsistent_loops;
        tie_vertices += o.tie_vertices;
        shallow_tie_vertices += o.shallow_tie_vertices;
        edge_points += o.edge_points;
        tangled_pillows += o.tangled_pillows;
        tangled_pillows_left += o.tangled_pillows_left;
        cone_refits += o.cone_refits;
        return *this;
    }
    // The per-cell placement's counters (place_cell_vertices.h).
    Stats& operator+=(const PlaceCellVerticesStats& o) {
        attachment_fallbacks += o.attachment_fallbacks;
        placement_fallbacks += o.placement_fallbacks;
        tie_vertices += o.tie_vertices;
        shallow_tie_vertices += o.shallow_tie_vertices;
        cone_refits += o.cone_refits;
        return *this;
    }
};

class Mesher {
public:
    // `ws`: the workspace's buffers, or null for a call without one.
    // `record_cells`: fill FineMesh::vertex_cell (and vertex_edge).
    // `frame`: the volume is a copy of a region of a larger grid (see
    // GridFrame), or null.
    Mesher(const VolumeView& v, const DualContourParams& p,
           DualContourWorkspace::Buffers* ws, bool record_cells = false,
           const GridFrame* frame = nullptr)
        : view_(v), params_(p), ws_(ws), record_cells_(record_cells),
          framed_(frame != nullptr) {
        const auto& d = v.dims();
        sampler_.view = v;
        sampler_.nx = d.x();
        sampler_.ny = d.y();
        sampler_.nz = d.z();
        sampler_.padded = p.close_boundary;
        if (p.close_boundary) sampler_.outside = value_range(v).min;
        grid_.lo = p.close_boundary ? -1 : 0;
        const long extra = p.close_boundary ? 1 : -1;
        grid_.ncx = d.x() + extra;
        grid_.ncy = d.y() + extra;
        grid_.ncz = d.z() + extra;
        tie_depth_ = detail::float32_tie_depth(
            v, Eigen::Vector3d::Constant(double(grid_.lo)),
            Eigen::Vector3d(double(grid_.lo + grid_.ncx), double(grid_.lo + grid_.ncy),
                            double(grid_.lo + grid_.ncz)));
        if (frame) {
            offset_ = frame->offset;
            tie_depth_ = frame->tie_depth;
        }
    }

    FineMesh run();

private:
    using Buffers = DualContourWorkspace::Buffers;

    // The workspace's slot for a buffer, or null without a workspace.
    template <class Vector>
    Vector* slot(Vector Buffers::*member) const {
        return ws_ ? &(ws_->*member) : nullptr;
    }

    bool positive(double value) const { return value >= params_.isovalue; }

    void load(long i, long j, long k, CellCorners& c) const {
        sampler_.corners(i, j, k, c.value);
        c.isovalue = params_.isovalue;
    }

    // Sign bits of sample row (j, k) of the grid (padding included): bit
    // i − lo of word (i − lo) / 64 is the sign of sample (i, j, k).
    const std::uint64_t* sign_row(long j, long k) const {
        return sign_bits_.data() +
               (std::size_t(k - grid_.lo) * std::size_t(grid_.ncy + 1) +
                std::size_t(j - grid_.lo)) *
                   sign_words_;
    }

    void build_sign_bits();

    bool sign_at(long i, long j, long k) const {
        const long x = i - grid_.lo;
        return (sign_row(j, k)[std::size_t(x / 64)] >> (x % 64) & 1) != 0;
    }

    std::size_t mark_active_cells(std::size_t r,
                                  std::span<std::uint64_t> bits) const;

    std::size_t count_active_blocks(std::size_t& blocks) const;

    void find_active_cells(DualContourStats& stats);

    // Look-ups of the neighbours of cells visited in list order (one task's
    // range): one cursor per neighbouring row, advanced along it, so a
    // sweep costs O(row length) per row instead of a binary search per
    // look-up; a look-up behind the cursor falls back to binary search.
    class Neighbours {
    public:
        explicit Neighbours(const Mesher& m) : m_(m) {}
        // The active cell (i, j, k), which lies within one step of c.
        const ActiveCell* find(const ActiveCell& c, long i, long j, long k) {
            if (!m_.grid_.contains(i, j, k)) return nullptr;
            return find_in_grid(c, i, j, k);
        }
        // The same, for a neighbour that must be active: every cell around
        // a cut edge (or across a face with a contour segment) has corners
        // of both signs, so a miss is a broken active-cell list.
        // \pre (i, j, k) is in the grid (the face passes test that once
        // per cell or ring, not per look-up).
        const ActiveCell& at(const ActiveCell& c, long i, long j, long k) {
            const ActiveCell* n = find_in_grid(c, i, j, k);
            if (!n)
                throw std::logic_error(
                    "dual_contour: an active neighbour is missing");
            return *n;
        }

    private:
        const ActiveCell* find_in_grid(const ActiveCell& c, long i, long j,
                                       long k) {
            Cursor& cur =
                cursor_[std::size_t((j - c.j + 1) * 3 + (k - c.k + 1))];
            const std::size_t r = m_.grid_.row(j, k);
            const auto& cells = m_.cells_;
            if (r != cur.row) {
                cur.row = r;
                cur.begin = cur.pos = m_.row_offset_[r];
                cur.end = m_.row_offset_[r + 1];
            } else if (cur.pos > cur.begin && cells[cur.pos - 1].i >= i) {
                cur.pos = std::size_t(
                    std::lower_bound(
                        cells.begin() + std::ptrdiff_t(cur.begin),
                        cells.begin() + std::ptrdiff_t(cur.pos), i,
                        [](const ActiveCell& a, long x) { return a.i < x; }) -
                    cells.begin());
            }
            while (cur.pos < cur.end && cells[cur.pos].i < i) ++cur.pos;
            return cur.pos < cur.end && cells[cur.pos].i == i ? &cells[cur.pos]
                                                              : nullptr;
        }
        struct Cursor {
            std::size_t row = std::numeric_limits<std::size_t>::max();
            std::size_t begin = 0, pos = 0, end = 0;
        };
        const Mesher& m_;
        std::array<Cursor, 9> cursor_{};
    };

    void classify(const ActiveCell& c, PlannedCell& w,
                  const CellTopology* kept = nullptr) const;

    void plan_cells(DualContourStats& stats);

    // Calls f(chunk, first cell, end cell) for every chunk, in parallel.
    template <class F>
    void for_each_chunk(const F& f) {
        parallel_for(params_.policy, chunks_.size(), 1,
                     [&](std::size_t b, std::size_t e) {
            for (std::size_t q = b; q < e; ++q)
                f(chunks_[q], q * kCellGrain,
                  std::min((q + 1) * kCellGrain, cells_.size()));
        });
    }

    cube::SignCase sign_case_at(long i, long j, long k) const;

    static void copy_summary(const ActiveCell& from, ActiveCell& to);

    // Sign cases whose cell topology the signs alone decide
    // (sign_determines_topology: one disk, one vertex). Their summary is computed
    // once, by classifying a ±1 cell of that case; most active cells are of
    // such a case and skip classification in the planning pass (the fill
    // pass classifies every cell and checks it agrees).
    struct SignOnlySummary {
        bool valid = false;
        ActiveCell cell{};
        // plan_cell_vertices of the case's topology (it reads no centre
        // value, the only per-cell part of such a topology).
        CellVertexPlan plan{};
    };
    static const std::array<SignOnlySummary, 256>& sign_determined_summaries();

    static void summarize(const PlannedCell& w, ActiveCell& c);

    // Crossings on the volume's box: one vertex per cut grid edge lying on
    // a box face, in increasing edge-key order.
    std::uint64_t edge_key(long i, long j, long k, int axis) const {
        return ((std::uint64_t(k) * std::uint64_t(sampler_.ny) +
                 std::uint64_t(j)) * std::uint64_t(sampler_.nx) +
                std::uint64_t(i)) * 3 + std::uint64_t(axis);
    }

    void collect_boundary_vertices();

    std::uint32_t boundary_vertex(long i, long j, long k, int axis) const {
        const std::uint64_t key = edge_key(i, j, k, axis);
        const auto it = std::lower_bound(boundary_keys_.begin(),
                                         boundary_keys_.end(), key);
        return std::uint32_t(cell_vertices_ +
                             std::size_t(it - boundary_keys_.begin()));
    }

    // Every ring and face neighbour of c lies in the grid: lo < i < lo +
    // ncx − 1 on each axis.
    bool is_interior(const ActiveCell& c) const {
        const auto inside = [&](long x, long n) {
            return x > grid_.lo && x < grid_.lo + n - 1;
        };
        return inside(c.i, grid_.ncx) && inside(c.j, grid_.ncy) &&
               inside(c.k, grid_.ncz);
    }

    std::uint16_t owned_edge_points(const ActiveCell& c) const;
    int owned_edge_point_count(const ActiveCell& c) const;

    std::uint32_t edge_point_id(const ActiveCell& c, int e,
                                Neighbours& near) const;

    // Embedded meshes, per cell, enumerated identically for counting and
    // writing (docs/self-intersections.md): the pillows of multi-loop
    // components (inner faces, over edge crossings); for each contour
    // segment on a high face, the diamond of the two cells' vertices and
    // the segment's two crossings, as a quad for the final split (or the
    // one triangle on this side when the other cell is a tube, whose rim
    // triangles are its inner faces); on a box face, the triangle of the
    // cell's vertex and the segment's two crossings.
    // `emit(vertices, n, diamond)`; diamond is null for triangles.
    template <bool kIds, class Emit>
    void for_each_embedded_face(const ActiveCell& c,
                                const std::array<std::int8_t, 3>* inner,
                                Neighbours& near, Emit&& emit) const {
        const auto low_positive = [&](int edge) {
            return bool((c.sign_case >>
                         cube::kEdgeCorners[std::size_t(edge)][0]) & 1);
        };
        for (int t = 0; t < c.inner_count; ++t) {
            std::uint32_t v[3] = {0, 0, 0};
            if constexpr (kIds)
                for (int q = 0; q < 3; ++q) {
                    const int id = inner[t][std::size_t(q)];
                    v[q] = id >= kEdgePoint
                               ? edge_point_id(c, id - kEdgePoint, near)
                               : c.first_vertex + std::uint32_t(id);
                }
            emit(v, 3, static_cast<const Diamond*>(nullptr));
        }
        const bool interior = is_interior(c);
        int first_segment = 0;
        for (int f = 0; f < 6; ++f) {
            const int segments = c.segments_on(f);
            first_segment += segments;
            if (segments == 0) continue;
            const int axis = f / 2;
            long ni = c.i, nj = c.j, nk = c.k;
            (axis == 0 ? ni : axis == 1 ? nj : nk) += (f % 2) ? 1 : -1;
            const bool on_box = !interior && !grid_.contains(ni, nj, nk);
            if (!on_box && f % 2 == 0) continue;  // owned by the lower cell
            if (on_box && params_.close_boundary) continue;
            const ActiveCell* d = on_box ? nullptr : &near.at(c, ni, nj, nk);
            for (int s = first_segment - segments; s < first_segment; ++s) {
                const auto& fe = cube::kFaceEdges[std::size_t(f)];
                const auto seg = c.segment(s);
                const int e0 = fe[std::size_t(seg[0])];
                const int e1 = fe[std::size_t(seg[1])];
                const int a = c.edge_vertex(e0);
                const int b = d ? d->edge_vertex(kAcrossEdge[std::size_t(f)]
                                                            [std::size_t(e0)])
                                : kTubeEdge;
                if (a == kTubeEdge && b == kTubeEdge) continue;
                const bool precedes =
                    cell_precedes_neighbour(e0, f, low_positive(e0));
                std::uint32_t p0 = 0, p1 = 0, va = 0, vb = 0;
                if constexpr (kIds) {
                    p0 = edge_point_id(c, e0, near);
                    p1 = edge_point_id(c, e1, near);
                    va = c.first_vertex + std::uint32_t(a);
                    if (d) vb = d->first_vertex + std::uint32_t(b);
                }
                // Chord halves of the diamond: this cell's and the other's.
                const std::uint32_t half_a[3] = {va, precedes ? p1 : p0,
                                                 precedes ? p0 : p1};
                const std::uint32_t half_b[3] = {vb, precedes ? p0 : p1,
                                                 precedes ? p1 : p0};
                if (on_box || b == kTubeEdge) {
                    emit(half_a, 3, static_cast<const Diamond*>(nullptr));
                } else if (a == kTubeEdge) {
                    emit(half_b, 3, static_cast<const Diamond*>(nullptr));
                } else {
                    // Quad (X, p1, Y, p0), X → Y the dual edge in the
                    // orientation of the quad around e0.
                    const std::uint32_t v[4] = {precedes ? va : vb, p1,
                                                precedes ? vb : va, p0};
                    // Chords also where either cell has several vertices:
                    // its cones are then checked against each other
                    // (cones_cross), which needs them known in the cell.
                    const Diamond info{c.i, c.j, c.k, std::uint8_t(axis),
                                       segments == 2 || c.vertex_count > 1 ||
                                           d->vertex_count > 1};
                    emit(v, 4, &info);
                }
            }
        }
    }

    // An interior cell with quiet high faces emits only its inner
    // triangles and one quad per owned cut edge: for_each_face stops before
    // the face loop, count_faces counts it from its plan without walking.
    static bool emits_only_owned_quads(const ActiveCell& c, bool interior) {
        return interior && (c.flags & kQuietHighFaces);
    }

    // The faces a cell owns, enumerated identically for counting and
    // writing. `emit(vertices, n, is_fill)` receives global vertex ids in
    // order; `inner` holds the cell's inner triangles (local ids). When only
    // counting (`kIds` false) the ids of inner faces, quads and box
    // triangles are not looked up (zeros are emitted); fill polygons need
    // them, as a polygon whose ends share a vertex degenerates.
    template <bool kIds, class Emit>
    void for_each_face(const ActiveCell& c,
                       const std::array<std::int8_t, 3>* inner,
                       Neighbours& near, Emit&& emit) const {
        const auto global = [&](const ActiveCell& cell, int edge) {
            return cell.first_vertex + std::uint32_t(cell.edge_vertex(edge));
        };
        const auto low_positive = [&](int edge) {
            return bool((c.sign_case >>
                         cube::kEdgeCorners[std::size_t(edge)][0]) & 1);
        };
        // Inner faces of split components.
        for (int t = 0; t < c.inner_count; ++t) {
            std::uint32_t v[3] = {0, 0, 0};
            if constexpr (kIds)
                for (int q = 0; q < 3; ++q)
                    v[q] = c.first_vertex +
                           std::uint32_t(inner[t][std::size_t(q)]);
            emit(v, 3, false);
        }
        // Quads of the three edges at V0 (and, on the box, the partial rings
        // of every cut edge this cell is first in). Ring cells lie within one
        // step on each axis, so away from the box every ring is complete and
        // only the owned edges can emit.
        const bool interior = is_interior(c);
        const std::uint16_t edges =
            interior ? std::uint16_t(kCutEdges[c.sign_case] & kOwnedEdges)
                     : kCutEdges[c.sign_case];
        for (unsigned left = edges; left != 0; left &= left - 1) {
            const int e = std::countr_zero(left);
            const EdgeRing& ring = kEdgeRings[std::size_t(e)];
            // The ring cells inside the grid are exactly the active ones
            // (they all hold the cut edge).
            std::array<bool, 4> in{true, true, true, true};
            int present = 4;
            if (!interior) {
                present = 0;
                for (int r = 0; r < 4; ++r) {
                    const auto& o = ring.offset[std::size_t(r)];
                    in[std::size_t(r)] =
                        grid_.contains(c.i + o[0], c.j + o[1], c.k + o[2]);
                    present += in[std::size_t(r)];
                }
            }
            const auto ring_vertex = [&](int r) {
                const auto& o = ring.offset[std::size_t(r)];
                const ActiveCell& n =
                    r == ring.self
                        ? c
                        : near.at(c, c.i + o[0], c.j + o[1], c.k + o[2]);
                return global(n, ring.local_edge[std::size_t(r)]);
            };
            const bool pos = low_positive(e);
            if (present == 4) {
                if (ring.self != 2) continue;  // owned by the V0 cell
                std::uint32_t v[4] = {0, 0, 0, 0};
                if constexpr (kIds) {
                    for (int r = 0; r < 4; ++r) v[r] = ring_vertex(r);
                    if (!pos) std::swap(v[1], v[3]);
                }
                emit(v, 4, false);
            } else if (present == 2 && !params_.close_boundary) {
                // Edge on a box face: its two cells are adjacent in the ring;
                // the crossing stands in for the two missing cells.
                const int next = (ring.self + 1) % 4;
                if (!in[std::size_t(next)]) continue;
                std::uint32_t v[3] = {0, 0, 0};
                if constexpr (kIds) {
                    const auto& a = cube::kEdgeCorners[std::size_t(e)];
                    const auto& o = cube::kCornerOffset[std::size_t(a[0])];
                    const int axis = cube::kEdgeAxis[std::size_t(e)];
                    v[0] = global(c, e);
                    v[1] = ring_vertex(next);
                    v[2] = boundary_vertex(c.i + o[0], c.j + o[1], c.k + o[2],
                                           axis);
                    if (!pos) std::swap(v[0], v[1]);
                }
                emit(v, 3, false);
            }
        }
        // Face segments: fill polygons on the high faces, boundary polygons
        // on faces that lie on the box.
        if (emits_only_owned_quads(c, interior)) return;
        int first_segment = 0;
        for (int f = 0; f < 6; ++f) {
            const int segments = c.segments_on(f);
            first_segment += segments;
            if (segments == 0) continue;
            const int axis = f / 2;
            long ni = c.i, nj = c.j, nk = c.k;
            (axis == 0 ? ni : axis == 1 ? nj : nk) += (f % 2) ? 1 : -1;
            const bool on_box = !interior && !grid_.contains(ni, nj, nk);
            if (!on_box && f % 2 == 0) continue;  // owned by the lower cell
            if (!on_box && (c.flags & kQuietHighFaces)) continue;
            if (on_box && params_.close_boundary) continue;
            const ActiveCell* d = on_box ? nullptr : &near.at(c, ni, nj, nk);
            for (int s = first_segment - segments; s < first_segment; ++s) {
                const auto& fe = cube::kFaceEdges[std::size_t(f)];
                const auto seg = c.segment(s);
                const int e0 = fe[std::size_t(seg[0])];
                const int e1 = fe[std::size_t(seg[1])];
                std::uint32_t other0 = 0, other1 = 0;
                if (on_box) {
                    const auto x = [&](int e) {
                        const auto& o = cube::kCornerOffset[std::size_t(
                            cube::kEdgeCorners[std::size_t(e)][0])];
                        return boundary_vertex(
                            c.i + o[0], c.j + o[1], c.k + o[2],
                            cube::kEdgeAxis[std::size_t(e)]);
                    };
                    other0 = x(e0);
                    other1 = x(e1);
                } else {
                    other0 = global(*d, kAcrossEdge[std::size_t(f)]
                                                   [std::size_t(e0)]);
                    other1 = global(*d, kAcrossEdge[std::size_t(f)]
                                                   [std::size_t(e1)]);
                }
                std::array<std::uint32_t, 4> poly{other0, global(c, e0),
                                                  global(c, e1), other1};
                if (!cell_precedes_neighbour(e0, f, low_positive(e0)))
                    poly = {other1, global(c, e1), global(c, e0), other0};
                std::uint32_t v[4];
                int n = 0;
                for (int q = 0; q < 4; ++q)
                    if (poly[std::size_t(q)] !=
                        poly[std::size_t((q + 3) % 4)])
                        v[n++] = poly[std::size_t(q)];
                if (n >= 3) emit(v, n, true);
            }
        }
    }

    void count_faces();

    // World position of cell-local point p of cell c: from the grid's
    // integer cell index (see GridFrame), so that a region's copy writes
    // the bits the whole grid's mesh has.
    Eigen::Vector3d to_world(const ActiveCell& c, const Eigen::Vector3d& p) const {
        return view_.to_world(Eigen::Vector3d(double(c.i + offset_.x()),
                                              double(c.j + offset_.y()),
                                              double(c.k + offset_.z())) + p);
    }







    bool tube_across(const ActiveCell& c, int f) const;

    static bool is_segment(const CellTopology& topo, int g, int e, int f);

    // Pillow triangles plus one chord triangle per cut edge.
    static constexpr int kMaxCellTriangles = kMaxInnerTriangles + 12;

    bool pillows_cross(const ActiveCell& c, const PlannedCell& w,
                       const std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
                       const std::array<Eigen::Vector3d, 12>& crossing) const;

    bool untangle_pillows(const ActiveCell& c, PlannedCell& w,
                          std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
                          const std::array<Eigen::Vector3d, 12>& crossing,
                          int& moved_to_ties) const;

    void place_cell(const ActiveCell& c, PlannedCell& w, CellVertexPositions& out,
                    Stats& st) const;

    Eigen::Vector3d edge_crossing(const CellValues& t, int e,
                                  bool& clamped) const;

    void write_edge_points(const ActiveCell& c, const PlannedCell& w,
                           IndexedMesh& mesh, Stats& st);

    Stats fill(DualContourResult& out);

    void split_diamonds(IndexedMesh& mesh, DualContourStats& st);

    void finish(FineMesh& out, const Stats& s);

    VolumeView view_;
    DualContourParams params_;
    double tie_depth_ = 0;  // cell units
    PaddedSampler sampler_;
    CellGrid grid_;
    std::size_t sign_words_ = 0;  // words per sample row of sign_bits_
    std::vector<std::uint64_t> sign_bits_;
    std::vector<std::size_t> row_offset_;
    std::vector<ActiveCell, DefaultInit<ActiveCell>> cells_;
    std::vector<ChunkOffsets> chunks_;
    // Per chunk, the topology of each cell that is not sign-determined, in
    // list order (288 bytes each; 7 % of brainsmall's active cells, none of
    // the analytic fields'): the fill pass takes it instead of classifying
    // the cell again.
    std::vector<std::vector<CellTopology>> kept_topology_;
    std::vector<std::uint64_t> boundary_keys_;
    // Per vertex: 0, 1 = may coincide with another, kTieVertex = placed on
    // the tie-perturbed surface.
    std::vector<std::uint8_t> suspect_;
    std::vector<Diamond> diamonds_;  // embedded meshes: per quad of the fill
    static constexpr std::uint8_t kTieVertex = 2;
    // Per vertex with record_vertex_cells: its cell (see DualContourResult).
    std::vector<std::int64_t> vertex_cell_;
    std::vector<std::int64_t> vertex_edge_;  // embedded, with vertex_cell_
    DualContourWorkspace::Buffers* ws_ = nullptr;
    bool record_cells_ = false;
    bool framed_ = false;  // a GridFrame was given
    Eigen::Vector3i offset_ = Eigen::Vector3i::Zero();  // GridFrame::offset

    // DualContourResult::vertex_edge of the edge from sample (i, j, k).
    std::int64_t edge_id(long i, long j, long k, int axis) const {
        const std::int64_t x = i - grid_.lo, y = j - grid_.lo, z = k - grid_.lo;
        return ((z * (grid_.ncy + 1) + y) * (grid_.ncx + 1) + x) * 3 + axis;
    }

    std::int64_t cell_id(const ActiveCell& c) const {
        return ((std::int64_t(c.k) - grid_.lo) * grid_.ncy +
                (std::int64_t(c.j) - grid_.lo)) * grid_.ncx +
               (std::int64_t(c.i) - grid_.lo);
    }

    void compact(IndexedMesh& mesh,
                        std::vector<std::array<std::uint32_t, 3>>& tris,
                        std::vector<std::array<std::uint32_t, 4>>& quads,
                        std::vector<std::uint8_t>* flags);

    std::size_t count_tie_only_components(const IndexedMesh& mesh);

    std::size_t weld_coincident(IndexedMesh& mesh, std::size_t& dropped);
    std::size_t cell_vertices_ = 0;
    std::size_t triangle_total_ = 0, quad_total_ = 0;
};

}  // namespace isoray::detail
