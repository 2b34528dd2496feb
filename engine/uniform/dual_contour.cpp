#include "engine/uniform/dual_contour.h"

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
#include "engine/uniform/plan_cell_vertices.h"
#include "engine/cell/solve_cubic.h"
#include "engine/mesh/split_quads.h"
#include "engine/mesh/triangles_intersect.h"

namespace isoray {
namespace {

// Cells per block edge of DualContourStats' block census.
constexpr long kBlock = 8;
// Active cells handed to one task: enough fill work per task (a few
// hundred cells) to dwarf TBB's scheduling cost per task.
constexpr std::size_t kCellGrain = 256;
// Sample or cell rows (or blocks) handed to one task in the sweeps.
constexpr std::size_t kRowGrain = 16;

template <class T>
struct Sampler {
    const T* s = nullptr;
    long nx = 0, ny = 0, nz = 0;
    bool padded = false;
    double outside = 0.0;
    double operator()(long i, long j, long k) const {
        if (padded && (i < 0 || j < 0 || k < 0 || i >= nx || j >= ny ||
                       k >= nz))
            return outside;
        return double(s[(std::size_t(k) * std::size_t(ny) + std::size_t(j)) *
                            std::size_t(nx) +
                        std::size_t(i)]);
    }
};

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
void move_emptied(Vector& to, Vector& from) {
    to = std::exchange(from, Vector());
    to.clear();
}

// Bytes of capacity of `v`.
template <class Vector>
std::size_t capacity_bytes_of(const Vector& v) {
    return v.capacity() * sizeof(typename Vector::value_type);
}

}  // namespace

// Every buffer of the mesher that grows with its input, kept emptied
// between calls (see DualContourWorkspace).
struct DualContourWorkspace::Buffers {
    std::vector<std::uint64_t> sign_bits, active_bits, boundary_keys;
    std::vector<std::size_t> row_offset;
    std::vector<ActiveCell, DefaultInit<ActiveCell>> cells;
    std::vector<ChunkOffsets> chunks;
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
        return capacity_bytes_of(sign_bits) + capacity_bytes_of(active_bits) +
               capacity_bytes_of(boundary_keys) +
               capacity_bytes_of(row_offset) + capacity_bytes_of(cells) +
               capacity_bytes_of(chunks) + kept_topology_bytes() +
               capacity_bytes_of(suspect) +
               capacity_bytes_of(vertex_cell) + capacity_bytes_of(points) +
               capacity_bytes_of(triangles) + capacity_bytes_of(quads);
    }
    std::size_t kept_topology_bytes() const {
        std::size_t n = capacity_bytes_of(kept_topology);
        for (const auto& v : kept_topology) n += capacity_bytes_of(v);
        return n;
    }
};

namespace {

// A buffer the mesher is done with: back to the workspace's slot (emptied)
// when there is one, else freed. (Move-assigning empties frees; `= {}`
// would keep the capacity.)
template <class Vector>
void put_back(Vector& v, Vector* slot) {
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

// The root of f on segment a → b whose two sides are the regions of
// component `comp`, nearest the segment's middle.
bool root_on_component(const CellValues& t, const TrilinearMonomials& m,
                       const CellTopology& topo, int comp,
                       const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       Eigen::Vector3d& out) {
    const CubicRoots roots = solve_cubic(segment_cubic(m, a, b), {});
    const CellComponent& cc = topo.components[std::size_t(comp)];
    double best = std::numeric_limits<double>::infinity();
    bool found = false;
    for (int r = 0; r < roots.count; ++r) {
        const double tr = roots.t[std::size_t(r)];
        const double lo = r == 0 ? 0.0 : roots.t[std::size_t(r - 1)];
        const double hi =
            r + 1 == roots.count ? 1.0 : roots.t[std::size_t(r + 1)];
        if (!(lo < tr && tr < hi)) continue;  // double root: no clean sides
        const int ra = region_at(topo, t, a + 0.5 * (lo + tr) * (b - a));
        const int rb = region_at(topo, t, a + 0.5 * (tr + hi) * (b - a));
        const bool matches =
            (ra == cc.positive_region && rb == cc.negative_region) ||
            (rb == cc.positive_region && ra == cc.negative_region);
        if (matches && std::abs(tr - 0.5) < best) {
            best = std::abs(tr - 0.5);
            out = a + tr * (b - a);
            found = true;
        }
    }
    return found;
}

// root_on_component on cut edge e shrunk toward the cell centre by the
// fraction h (a segment parallel to e).
bool root_on_shrunk_edge(const CellValues& t, const TrilinearMonomials& m,
                         const CellTopology& topo, int comp, int e, double h,
                         Eigen::Vector3d& out) {
    const Eigen::Vector3d centre(0.5, 0.5, 0.5);
    const Eigen::Vector3d p0 = corner_position(cube::kEdgeCorners[std::size_t(e)][0]);
    const Eigen::Vector3d p1 = corner_position(cube::kEdgeCorners[std::size_t(e)][1]);
    return root_on_component(t, m, topo, comp, p0 + h * (centre - p0),
                             p1 + h * (centre - p1), out);
}

// Distance of a cell-local point to the cell's boundary (cell units).
double depth_inside(const Eigen::Vector3d& p) {
    double d = 1.0;
    for (int a = 0; a < 3; ++a) d = std::min({d, p[a], 1.0 - p[a]});
    return d;
}

// Points closer than this to the cell boundary (cell units) are moved: a
// vertex on a face, edge or corner (ties, tangencies) would coincide with
// its neighbour's.
constexpr double kMinDepth = 0.02;
// A vertex closer than this to its cell's boundary (cell units) is taken as
// lying on it (a tie), and is re-placed on the perturbed surface.
constexpr double kTieDepth = 1e-9;
// Vertices of two cells can share a world position only where both lie on
// the cells' common boundary, up to the rounding of cell index + local
// position and of the index → world map (~1e-10 cell units for indices
// below 2^20, as for kMinSeparation): a vertex deeper than this (cell
// units, 10⁴ times that) is never a weld candidate.
constexpr double kWeldDepth = 1e-6;
// Smallest distance (cell units) between two vertices of one cell: far
// above double rounding at any grid coordinate (cell indices < 2^20 leave
// ~1e-10 of relative precision), far below any feature worth keeping.
constexpr double kMinSeparation = 1e-9;
// Perturbation of the isovalue for ties, relative to the cell's max|T|: the
// first and the largest tried (see Mesher::place).
constexpr double kTieOffset = 1e-8;
constexpr double kTieOffsetMax = 1e-3;
// Float32 steps that no three vertices of a tie cell may come closer to
// one line than (a rounded corner moves less than one step).
constexpr double kTieLineSteps = 4;

// Whether a corner lies below iso by less than the largest tie
// perturbation (relative values, kTieOffsetMax·max|T|).
bool near_tie_below(const CellValues& t) {
    const double band = kTieOffsetMax * value_scale(t);
    return std::any_of(t.begin(), t.end(),
                       [&](double x) { return x < 0.0 && x > -band; });
}
// Whether a corner is within kNearTie·max|T| of iso without equalling it:
// the surface then passes closer to that corner than is worth resolving
// exactly (a vertex there is treated as a tie vertex when shallow).
constexpr double kNearTie = 1e-9;
bool near_tie(const CellValues& t) {
    const double band = kNearTie * value_scale(t);
    return std::any_of(t.begin(), t.end(),
                       [&](double x) { return x != 0.0 && std::abs(x) < band; });
}

// Distance of a corner of triangle (a, b, c) to the line through the other
// two, taken at the longest side (twice the area over it), in the points'
// units.
double triangle_height(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                       const Eigen::Vector3d& c) {
    const Eigen::Vector3d ab = b - a, ac = c - a, bc = c - b;
    const double longest = std::max({ab.norm(), ac.norm(), bc.norm()});
    return longest > 0 ? ab.cross(ac).norm() / longest : 0.0;
}

// Triples of a cell's vertices of one component that lie on one line
// (height below kMinSeparation, cell units): at a tie the exact surface can
// hold straight segments, and a fan or pillow over vertices on one would be
// flat. (Vertices of different components share no face.)
using VertexTriple = std::array<std::int8_t, 3>;
constexpr int kMaxLineTriples = 8;
int collinear_triples(const std::array<Eigen::Vector3d, kMaxCellVertices>& p,
                      const CellVertexPlan& plan,
                      std::array<VertexTriple, kMaxLineTriples>& out) {
    const int n = plan.vertex_count;
    const auto component = [&](int v) {
        return plan.vertices[std::size_t(v)].component;
    };
    int found = 0;
    for (int a = 0; a < n; ++a)
        for (int b = a + 1; b < n; ++b)
            for (int c = b + 1; c < n; ++c)
                if (component(a) == component(b) && component(b) == component(c) &&
                    triangle_height(p[std::size_t(a)], p[std::size_t(b)],
                                    p[std::size_t(c)]) < kMinSeparation &&
                    found < kMaxLineTriples)
                    out[std::size_t(found++)] = {std::int8_t(a), std::int8_t(b),
                                                 std::int8_t(c)};
    return found;
}

// Candidate points of component `comp`: for each of its cut edges, the
// edge shrunk toward the cell centre by each fraction h of `shrink` is a
// segment parallel to it; every root there with the component's two regions
// on its sides is passed to `visit(y)`, edges in order, then h in order.
template <class Visit>
void for_each_component_point(const CellValues& t, const TrilinearMonomials& m,
                              const CellTopology& topo, int comp,
                              std::initializer_list<double> shrink,
                              Visit&& visit) {
    for (int e = 0; e < 12; ++e) {
        if (!((topo.components[std::size_t(comp)].edge_mask >> e) & 1)) continue;
        for (double h : shrink) {
            Eigen::Vector3d y;
            if (root_on_shrunk_edge(t, m, topo, comp, e, h, y)) visit(y);
        }
    }
}

// The deepest point of component `comp` among the roots on segments
// parallel to its cut edges, shrunk toward the cell centre by h; `p` is
// replaced only if a deeper point is found.
//
// The result is the first deepest candidate in for_each_component_point's
// order (edges, then h), but the candidates are visited h first: a root on
// the segment of shrink h lies h/2 from the two faces along its edge, so
// once a candidate deeper than h/2 is found no smaller h can win and those
// solves are skipped (most moved vertices stop after the h = 0.5 pass).
void move_inside(const CellValues& t, const TrilinearMonomials& m,
                 const CellTopology& topo, int comp, Eigen::Vector3d& p) {
    if (depth_inside(p) >= kMinDepth) return;
    constexpr std::array<double, 4> kShrink = {0.5, 0.35, 0.2, 0.1};
    // h/2 with room for the rounding of 1 − h/2 (cell units).
    constexpr double kBoundSlack = 1e-12;
    const std::uint16_t edges = topo.components[std::size_t(comp)].edge_mask;
    double best = depth_inside(p);
    int best_order = -1;  // e·4 + shrink index of the chosen candidate
    for (int h = 0; h < int(kShrink.size()); ++h) {
        const double shrink = kShrink[std::size_t(h)];
        if (0.5 * shrink + kBoundSlack < best) break;
        for (int e = 0; e < 12; ++e) {
            if (!((edges >> e) & 1)) continue;
            Eigen::Vector3d y;
            if (!root_on_shrunk_edge(t, m, topo, comp, e, shrink, y)) continue;
            const double d = depth_inside(y);
            const int order = e * int(kShrink.size()) + h;
            if (d > best || (d == best && best_order >= 0 && order < best_order))
                best = d, p = y, best_order = order;
        }
    }
}

// A tie piece can be a sliver along a cell edge or face, thinner than
// move_inside's shrinks reach. Moves p, a point of component `comp` closer
// than `depth` (cell units) to the cell's boundary, to the deepest root on
// the cut edges `edges` shrunk by 256, 64, 16 or 4 times `depth` (a root
// there lies at least half that from the faces along its edge), stopping at
// the first shrink that reaches `depth`.
void deepen_in_sliver(const CellValues& t, const TrilinearMonomials& m,
                      const CellTopology& topo, int comp, std::uint16_t edges,
                      double depth, Eigen::Vector3d& p) {
    double best = depth_inside(p);
    for (double k : {256.0, 64.0, 16.0, 4.0}) {
        if (best >= depth) return;
        const double shrink = k * depth;
        if (shrink > 0.5) continue;
        for (int e = 0; e < 12; ++e) {
            if (!((edges >> e) & 1)) continue;
            Eigen::Vector3d y;
            if (!root_on_shrunk_edge(t, m, topo, comp, e, shrink, y)) continue;
            const double d = depth_inside(y);
            if (d > best) best = d, p = y;
        }
    }
}

struct CellWork {
    CellCorners corners;
    CellValues values{};
    CellTopology topo;
    CellVertexPlan plan;
};

// A cell's placed vertices (cell-local), which of them are tie vertices,
// and the points they were chosen from. The fill pass keeps one per task
// and reuses it cell after cell (CellPoints alone is 1.5 KB).
struct CellPlacement {
    std::array<Eigen::Vector3d, kMaxCellVertices> pos{};
    std::array<bool, kMaxCellVertices> is_tie{};
    CellPoints points;
};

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
};

template <class T>
class Mesher {
public:
    // `ws`: the workspace's buffers, or null for a call without one.
    Mesher(const VolumeView& v, const DualContourParams& p,
           DualContourWorkspace::Buffers* ws)
        : view_(v), params_(p), sign_(p.isovalue), ws_(ws) {
        const auto& d = v.dims();
        sampler_.s = reinterpret_cast<const T*>(v.data);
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
    }

    DualContourResult run() {
        if (ws_) {
            move_emptied(sign_bits_, ws_->sign_bits);
            move_emptied(row_offset_, ws_->row_offset);
            move_emptied(cells_, ws_->cells);
            move_emptied(chunks_, ws_->chunks);
            // Not emptied: its per-chunk vectors are, by the plan pass.
            kept_topology_ = std::exchange(ws_->kept_topology, {});
            move_emptied(boundary_keys_, ws_->boundary_keys);
            move_emptied(suspect_, ws_->suspect);
            move_emptied(vertex_cell_, ws_->vertex_cell);
        }
        DualContourResult out;
        auto& seconds = out.stats.seconds;
        auto t = std::chrono::steady_clock::now();
        const auto lap = [&t] {
            const auto now = std::chrono::steady_clock::now();
            const double s = std::chrono::duration<double>(now - t).count();
            t = now;
            return s;
        };
        find_active_cells(out.stats);
        seconds.find_cells = lap();
        plan_cells(out.stats);
        seconds.plan_cells = lap();
        collect_boundary_vertices();
        put_back(sign_bits_, slot(&Buffers::sign_bits));  // its last reader
        count_faces();
        seconds.count_faces = lap();
        const Stats cell_stats = fill(out);
        seconds.fill = lap();
        finish(out, cell_stats);
        seconds.finish = lap();
        put_back(boundary_keys_, slot(&Buffers::boundary_keys));
        put_back(suspect_, slot(&Buffers::suspect));
        return out;
    }

private:
    using Buffers = DualContourWorkspace::Buffers;

    // The workspace's slot for a buffer, or null without a workspace.
    template <class Vector>
    Vector* slot(Vector Buffers::*member) const {
        return ws_ ? &(ws_->*member) : nullptr;
    }

    bool positive(double value) const { return value >= params_.isovalue; }

    void load(long i, long j, long k, CellCorners& c) const {
        for (int q = 0; q < 8; ++q) {
            const auto& o = cube::kCornerOffset[std::size_t(q)];
            c.value[std::size_t(q)] = sampler_(i + o[0], j + o[1], k + o[2]);
        }
        c.isovalue = params_.isovalue;
    }

    // Samples (·, j, k), or null for a row outside the volume (padding).
    const T* sample_row(long j, long k) const {
        if (j < 0 || k < 0 || j >= sampler_.ny || k >= sampler_.nz)
            return nullptr;
        return sampler_.s +
               (std::size_t(k) * std::size_t(sampler_.ny) + std::size_t(j)) *
                   std::size_t(sampler_.nx);
    }

    // Sign bits of sample row (j, k) of the grid (padding included): bit
    // i − lo of word (i − lo) / 64 is the sign of sample (i, j, k).
    const std::uint64_t* sign_row(long j, long k) const {
        return sign_bits_.data() +
               (std::size_t(k - grid_.lo) * std::size_t(grid_.ncy + 1) +
                std::size_t(j - grid_.lo)) *
                   sign_words_;
    }

    // Every sample's sign once, one bit each, row by row, in one straight
    // read of the volume: the sweeps for active cells, blocks and box
    // crossings read these bits, not the samples. Padding samples take the
    // sign of `outside`.
    void build_sign_bits() {
        const long samples = grid_.ncx + 1;  // per row, padding included
        sign_words_ = std::size_t((samples + 63) / 64);
        const std::size_t rows =
            std::size_t(grid_.ncy + 1) * std::size_t(grid_.ncz + 1);
        sign_bits_.assign(rows * sign_words_, 0);
        const bool outside_positive =
            sampler_.padded && positive(sampler_.outside);
        const long shift = -grid_.lo;  // bit of sample i is i + shift
        parallel_for(params_.policy, rows, kRowGrain,
                     [&](std::size_t r0, std::size_t r1) {
            for (std::size_t r = r0; r < r1; ++r) {
                const long j = grid_.lo + long(r) % (grid_.ncy + 1);
                const long k = grid_.lo + long(r) / (grid_.ncy + 1);
                std::uint64_t* out = sign_bits_.data() + r * sign_words_;
                const auto set = [out](long x) {
                    out[std::size_t(x / 64)] |= std::uint64_t{1} << (x % 64);
                };
                const T* row = sample_row(j, k);
                if (!row) {
                    if (outside_positive)
                        for (long x = 0; x < samples; ++x) set(x);
                    continue;
                }
                for (long i0 = 0; i0 < sampler_.nx; i0 += 64) {
                    const std::uint64_t w = detail::sign_word(
                        row + i0, int(std::min<long>(64, sampler_.nx - i0)),
                        sign_);
                    const long x = i0 + shift;
                    const std::size_t at = std::size_t(x / 64);
                    out[at] |= w << (x % 64);
                    // Bits shifted past the word: none when the row ends
                    // in it (its next word is the next row's, written by
                    // another task).
                    if (x % 64 != 0 && at + 1 < sign_words_)
                        out[at + 1] |= w >> (64 - x % 64);
                }
                if (outside_positive) {
                    set(0);
                    set(samples - 1);
                }
            }
        });
    }

    bool sign_at(long i, long j, long k) const {
        const long x = i - grid_.lo;
        return (sign_row(j, k)[std::size_t(x / 64)] >> (x % 64) & 1) != 0;
    }

    // Sets the bit of every active cell of cell row r (bit i − lo) and
    // returns how many. A cell is active iff its 8 corner signs differ: the
    // four sample rows (j or j + 1, k or k + 1) are combined 64 cells per
    // word, "some corner positive" and "every corner positive" over the
    // samples x and x + 1 of cell x.
    std::size_t mark_active_cells(std::size_t r,
                                  std::span<std::uint64_t> bits) const {
        const long j = grid_.lo + long(r) % grid_.ncy;
        const long k = grid_.lo + long(r) / grid_.ncy;
        const std::uint64_t* a = sign_row(j, k);
        const std::uint64_t* b = sign_row(j + 1, k);
        const std::uint64_t* c = sign_row(j, k + 1);
        const std::uint64_t* d = sign_row(j + 1, k + 1);
        std::size_t n = 0;
        // Each word's "some" and "every" once: word w + 1's are kept for the
        // next step.
        std::uint64_t some = a[0] | b[0] | c[0] | d[0];
        std::uint64_t every = a[0] & b[0] & c[0] & d[0];
        for (std::size_t w = 0; w < bits.size(); ++w) {
            std::uint64_t some_next = 0, every_next = 0;
            if (w + 1 < sign_words_) {
                some_next = a[w + 1] | b[w + 1] | c[w + 1] | d[w + 1];
                every_next = a[w + 1] & b[w + 1] & c[w + 1] & d[w + 1];
            }
            const std::uint64_t some2 = some | (some >> 1) | (some_next << 63);
            const std::uint64_t every2 =
                every & ((every >> 1) | (every_next << 63));
            std::uint64_t active = some2 & ~every2;
            const long last = grid_.ncx - long(64 * w);  // cells in this word
            if (last < 64) active &= (std::uint64_t{1} << last) - 1;
            bits[w] = active;
            n += std::size_t(std::popcount(active));
            some = some_next;
            every = every_next;
        }
        return n;
    }

    // 8³-cell blocks whose samples have both signs (a census for reports;
    // the word-wide sweep above needs no skipping).
    std::size_t count_active_blocks(std::size_t& blocks) const {
        const long nbx = (grid_.ncx + kBlock - 1) / kBlock;
        const long nby = (grid_.ncy + kBlock - 1) / kBlock;
        const long nbz = (grid_.ncz + kBlock - 1) / kBlock;
        blocks = std::size_t(nbx * nby * nbz);
        return parallel_reduce(
            params_.policy, blocks, kRowGrain * 64, std::size_t{0},
            [&](std::size_t b0, std::size_t b1) {
                std::size_t n = 0;
                for (std::size_t b = b0; b < b1; ++b) {
                    const long x0 = long(b) % nbx * kBlock;
                    const long y0 = long(b) / nbx % nby * kBlock;
                    const long z0 = long(b) / (nbx * nby) * kBlock;
                    const long len = std::min(kBlock, grid_.ncx - x0) + 1;
                    const std::uint64_t full = (std::uint64_t{1} << len) - 1;
                    const std::size_t at = std::size_t(x0 / 64);
                    const long s = x0 % 64;
                    bool some = false, every = true;
                    for (long z = z0; z <= std::min(z0 + kBlock, grid_.ncz); ++z)
                        for (long y = y0; y <= std::min(y0 + kBlock, grid_.ncy);
                             ++y) {
                            const std::uint64_t* row =
                                sign_row(grid_.lo + y, grid_.lo + z);
                            std::uint64_t v = row[at] >> s;
                            if (s + len > 64) v |= row[at + 1] << (64 - s);
                            v &= full;
                            some |= v != 0;
                            every &= v == full;
                        }
                    n += some && !every;
                }
                return n;
            },
            [](std::size_t x, std::size_t y) { return x + y; });
    }

    // 1–2. Sample signs and the sorted active-cell list.
    void find_active_cells(DualContourStats& stats) {
        build_sign_bits();
        stats.active_blocks = count_active_blocks(stats.blocks);

        // Per cell row, one bit per cell: set in the counting sweep, read
        // back by the fill (the samples are read once).
        const std::size_t nrows = std::size_t(grid_.ncy * grid_.ncz);
        const std::size_t words = std::size_t((grid_.ncx + 63) / 64);
        std::vector<std::uint64_t> active_bits;
        if (ws_) move_emptied(active_bits, ws_->active_bits);
        active_bits.assign(nrows * words, 0);
        row_offset_.assign(nrows + 1, 0);
        parallel_for(params_.policy, nrows, kRowGrain,
                     [&](std::size_t r0, std::size_t r1) {
            for (std::size_t r = r0; r < r1; ++r)
                row_offset_[r] = mark_active_cells(
                    r, std::span(active_bits).subspan(r * words, words));
        });
        const std::size_t total = exclusive_scan(std::span<std::size_t>(
            row_offset_.data(), nrows));
        row_offset_[nrows] = total;
        detail::resize_on_huge_pages(cells_, total);
        parallel_for(params_.policy, nrows, kRowGrain,
                     [&](std::size_t r0, std::size_t r1) {
            for (std::size_t r = r0; r < r1; ++r) {
                const long j = grid_.lo + long(r) % grid_.ncy;
                const long k = grid_.lo + long(r) / grid_.ncy;
                std::size_t at = row_offset_[r];
                for (std::size_t w = 0; w < words; ++w)
                    for (std::uint64_t bits = active_bits[r * words + w]; bits;
                         bits &= bits - 1) {
                        ActiveCell& c = cells_[at++];
                        c.i = std::int32_t(grid_.lo + long(w * 64) +
                                           std::countr_zero(bits));
                        c.j = std::int32_t(j);
                        c.k = std::int32_t(k);
                    }
            }
        });
        put_back(active_bits, slot(&Buffers::active_bits));
        stats.active_cells = total;
    }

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

    // `kept`: the topology the plan pass found for this cell, if any (then
    // it is not classified again).
    void classify(const ActiveCell& c, CellWork& w,
                  const CellTopology* kept = nullptr) const {
        load(c.i, c.j, c.k, w.corners);
        w.values = relative_values(w.corners);
        if (kept)
            w.topo = *kept;
        else
            classify_cell(w.corners, w.topo);
        const SignOnlySummary& known = sign_determined_summaries()[w.topo.sign_case];
        w.plan = known.valid ? known.plan
                             : plan_cell_vertices(w.topo, params_.embedded);
    }

    // 3. Per active cell: classify and plan; keep what the face passes need
    //    in the ActiveCell; count vertices → scan.
    void plan_cells(DualContourStats& stats) {
        chunks_.assign((cells_.size() + kCellGrain - 1) / kCellGrain, {});
        kept_topology_.resize(chunks_.size());
        const Stats s = parallel_reduce(
            params_.policy, cells_.size(), kCellGrain, Stats{},
            [&](std::size_t b, std::size_t e) {
                Stats st;
                CellWork w;
                std::size_t vertices = 0;
                bool several = false;
                const auto& sign_only = sign_determined_summaries();
                auto& kept = kept_topology_[b / kCellGrain];
                kept.clear();
                for (std::size_t q = b; q < e; ++q) {
                    ActiveCell& c = cells_[q];
                    const SignOnlySummary& known =
                        sign_only[sign_case_at(c.i, c.j, c.k)];
                    if (known.valid) {
                        copy_summary(known.cell, c);
                    } else {
                        classify(c, w);
                        st.tunnel_cells += w.topo.is_tunnel();
                        st.split_components += w.plan.split_components;
                        // Inner triangles are known from the topology alone.
                        w.plan.triangle_count = std::uint8_t(
                            inner_triangle_count(w.topo, params_.embedded));
                        summarize(w, c);
                        kept.push_back(w.topo);
                    }
                    vertices += c.vertex_count + owned_edge_point_count(c);
                    // Cleared below for the low neighbours of cells with
                    // several vertices. (An embedded mesh has a pair of
                    // triangles on every face segment.)
                    c.flags = c.vertex_count == 1 && !params_.embedded
                                  ? kQuietHighFaces
                                  : 0;
                    several |= c.vertex_count > 1;
                }
                chunks_[b / kCellGrain].vertices = vertices;
                chunks_[b / kCellGrain].has_several_vertex_cells = several;
                return st;
            },
            [](Stats a, const Stats& b) { return a += b; });
        stats.tunnel_cells = s.tunnel_cells;
        stats.split_components = s.split_components;
        std::size_t v = 0;
        for (ChunkOffsets& chunk : chunks_) {
            chunk.first_vertex = v;
            v += chunk.vertices;
        }
        if (v > std::numeric_limits<std::uint32_t>::max())
            throw InvalidInput("dual_contour: more than 2^32 vertices");
        cell_vertices_ = v;
        for_each_chunk([&](ChunkOffsets& chunk, std::size_t c0, std::size_t c1) {
            std::size_t at = chunk.first_vertex;
            for (std::size_t q = c0; q < c1; ++q) {
                cells_[q].first_vertex = std::uint32_t(at);
                at += cells_[q].vertex_count + owned_edge_point_count(cells_[q]);
            }
        });
        // A cell with several vertices makes its low neighbours' shared
        // faces able to carry fill polygons (serial: such cells are rare,
        // and a neighbour's flag may be cleared from two chunks).
        Neighbours near(*this);
        for (std::size_t q = 0; q < chunks_.size(); ++q) {
            if (!chunks_[q].has_several_vertex_cells) continue;
            const std::size_t c1 = std::min((q + 1) * kCellGrain, cells_.size());
            for (std::size_t x = q * kCellGrain; x < c1; ++x) {
                const ActiveCell& c = cells_[x];
                if (c.vertex_count <= 1) continue;
                for (int axis = 0; axis < 3; ++axis) {
                    const ActiveCell* low =
                        near.find(c, c.i - (axis == 0), c.j - (axis == 1),
                                  c.k - (axis == 2));
                    if (low)
                        cells_[std::size_t(low - cells_.data())].flags &=
                            std::uint8_t(~kQuietHighFaces);
                }
            }
        }
    }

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

    cube::SignCase sign_case_at(long i, long j, long k) const {
        unsigned sc = 0;
        for (int q = 0; q < 8; ++q) {
            const auto& o = cube::kCornerOffset[std::size_t(q)];
            sc |= unsigned(positive(sampler_(i + o[0], j + o[1], k + o[2])))
                  << q;
        }
        return cube::SignCase(sc);
    }

    // The summary fields of an ActiveCell (all but coordinates and offsets).
    static void copy_summary(const ActiveCell& from, ActiveCell& to) {
        to.edge_vertex_bits = from.edge_vertex_bits;
        to.vertex_count = from.vertex_count;
        to.inner_count = from.inner_count;
        to.sign_case = from.sign_case;
        to.segment_counts = from.segment_counts;
        to.segment_bits = from.segment_bits;
    }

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
    static const std::array<SignOnlySummary, 256>& sign_determined_summaries() {
        static const std::array<SignOnlySummary, 256> table = [] {
            std::array<SignOnlySummary, 256> out{};
            for (int sc = 1; sc < 255; ++sc) {
                if (!sign_determines_topology(cube::SignCase(sc))) continue;
                CellWork w;
                for (int q = 0; q < 8; ++q)
                    w.corners.value[std::size_t(q)] = ((sc >> q) & 1) ? 1 : -1;
                w.corners.isovalue = 0.0;
                w.topo = classify_cell(w.corners);
                w.plan = plan_cell_vertices(w.topo);
                out[std::size_t(sc)].plan = w.plan;
                w.plan.triangle_count =
                    std::uint8_t(inner_triangle_count(w.topo));
                if (w.plan.vertex_count != 1 || w.plan.triangle_count != 0 ||
                    w.topo.component_count != 1)
                    throw std::logic_error(
                        "dual_contour: a sign-determined case is not a disk");
                summarize(w, out[std::size_t(sc)].cell);
                out[std::size_t(sc)].valid = true;
            }
            return out;
        }();
        return table;
    }

    static void summarize(const CellWork& w, ActiveCell& c) {
        c.vertex_count = w.plan.vertex_count;
        c.inner_count = w.plan.triangle_count;
        c.sign_case = w.topo.sign_case;
        c.edge_vertex_bits = 0;
        for (int e = 0; e < 12; ++e)
            if ((w.topo.cut_edges >> e) & 1)
                c.edge_vertex_bits |=
                    std::uint64_t(w.plan.edge_vertex[std::size_t(e)])
                    << (5 * e);
        c.segment_counts = 0;
        c.segment_bits = {};
        int n = 0;
        for (int f = 0; f < 6; ++f) {
            int on_face = 0;
            for (int l = 0; l < w.topo.loop_count; ++l) {
                const CellLoop& loop = w.topo.loops[std::size_t(l)];
                for (int s = 0; s < loop.edge_count; ++s) {
                    if (loop.faces[std::size_t(s)] != f) continue;
                    const int e0 = loop.edges[std::size_t(s)];
                    const int e1 =
                        loop.edges[std::size_t((s + 1) % loop.edge_count)];
                    const auto& fe = cube::kFaceEdges[std::size_t(f)];
                    const auto at = [&](int e) {
                        return int(std::find(fe.begin(), fe.end(), e) -
                                   fe.begin());
                    };
                    c.segment_bits[std::size_t(n / 2)] |= std::uint8_t(
                        (at(e0) | at(e1) << 2) << (4 * (n % 2)));
                    ++n;
                    ++on_face;
                }
            }
            c.segment_counts |= std::uint16_t(on_face << (2 * f));
        }
    }

    // Crossings on the volume's box: one vertex per cut grid edge lying on
    // a box face, in increasing edge-key order.
    std::uint64_t edge_key(long i, long j, long k, int axis) const {
        return ((std::uint64_t(k) * std::uint64_t(sampler_.ny) +
                 std::uint64_t(j)) * std::uint64_t(sampler_.nx) +
                std::uint64_t(i)) * 3 + std::uint64_t(axis);
    }

    void collect_boundary_vertices() {
        boundary_keys_.clear();
        if (params_.close_boundary) return;
        const long n[3] = {sampler_.nx, sampler_.ny, sampler_.nz};
        for (long k = 0; k < n[2]; ++k)
            for (long j = 0; j < n[1]; ++j) {
                const bool jk_boundary =
                    j == 0 || k == 0 || j == n[1] - 1 || k == n[2] - 1;
                for (long i = 0; i < n[0];
                     i = (jk_boundary || i == n[0] - 1) ? i + 1 : n[0] - 1) {
                    const long p[3] = {i, j, k};
                    for (int a = 0; a < 3; ++a) {
                        if (p[a] + 1 >= n[a]) continue;
                        bool on_box = false;
                        for (int d = 0; d < 3; ++d)
                            if (d != a && (p[d] == 0 || p[d] == n[d] - 1))
                                on_box = true;
                        if (!on_box) continue;
                        if (sign_at(i, j, k) !=
                            sign_at(i + (a == 0), j + (a == 1), k + (a == 2)))
                            boundary_keys_.push_back(edge_key(i, j, k, a));
                    }
                }
            }
    }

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

    // Embedded meshes: c's cut edges at its V0 corner that lie off the box
    // (their four ring cells are in the grid). c owns their crossings,
    // numbered after its plan's vertices in edge order.
    std::uint16_t owned_edge_points(const ActiveCell& c) const {
        if (!params_.embedded) return 0;
        std::uint16_t m = std::uint16_t(kCutEdges[c.sign_case] & kOwnedEdges);
        if (is_interior(c)) return m;
        for (unsigned left = m; left != 0; left &= left - 1) {
            const int e = std::countr_zero(left);
            for (const auto& o : kEdgeRings[std::size_t(e)].offset)
                if (!grid_.contains(c.i + o[0], c.j + o[1], c.k + o[2])) {
                    m &= std::uint16_t(~(1u << e));
                    break;
                }
        }
        return m;
    }
    int owned_edge_point_count(const ActiveCell& c) const {
        if (!params_.embedded) return 0;
        if (is_interior(c)) return kOwnedCutEdgeCount[c.sign_case];
        return std::popcount(unsigned(owned_edge_points(c)));
    }

    // Embedded meshes: the vertex at the crossing of c's cut edge e: a box
    // crossing, or the one its owner (the cell at the edge's low end) has.
    std::uint32_t edge_point_id(const ActiveCell& c, int e,
                                Neighbours& near) const {
        const auto& lo = cube::kCornerOffset[std::size_t(
            cube::kEdgeCorners[std::size_t(e)][0])];
        const int axis = cube::kEdgeAxis[std::size_t(e)];
        const long i = c.i + lo[0], j = c.j + lo[1], k = c.k + lo[2];
        if (!params_.close_boundary) {
            const long p[3] = {i, j, k};
            const long n[3] = {sampler_.nx, sampler_.ny, sampler_.nz};
            for (int d = 0; d < 3; ++d)
                if (d != axis && (p[d] == 0 || p[d] == n[d] - 1))
                    return boundary_vertex(i, j, k, axis);
        }
        const ActiveCell& o =
            (i == c.i && j == c.j && k == c.k) ? c : near.at(c, i, j, k);
        const int v0_edge = axis == 0 ? 0 : axis == 1 ? 3 : 8;
        const unsigned below = unsigned(owned_edge_points(o)) &
                               ((1u << v0_edge) - 1u);
        return o.first_vertex + std::uint32_t(o.vertex_count) +
               std::uint32_t(std::popcount(below));
    }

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

    // 4. Face counts → scan.
    // Faces are built as triangles and quads; Triangles mode splits the
    // quads at the very end (split_quads), once every vertex is final.
    void count_faces() {
        for_each_chunk([&](ChunkOffsets& chunk, std::size_t c0, std::size_t c1) {
            Neighbours near(*this);
            std::uint32_t nt = 0, nq = 0;
            for (std::size_t q = c0; q < c1; ++q) {
                ActiveCell& cell = cells_[q];
                cell.first_triangle = std::uint16_t(nt);
                cell.first_quad = std::uint16_t(nq);
                if (params_.embedded) {
                    for_each_embedded_face<false>(
                        cell, nullptr, near,
                        [&](const std::uint32_t*, int n, const Diamond*) {
                            if (n == 4) ++nq;
                            else ++nt;
                        });
                    continue;
                }
                if (emits_only_owned_quads(cell, is_interior(cell))) {
                    nt += cell.inner_count;
                    nq += kOwnedCutEdgeCount[cell.sign_case];
                    continue;
                }
                for_each_face<false>(cell, nullptr, near,
                                     [&](const std::uint32_t*, int n, bool) {
                                         if (n == 4) ++nq;
                                         else ++nt;
                                     });
            }
            if (nt > std::numeric_limits<std::uint16_t>::max() ||
                nq > std::numeric_limits<std::uint16_t>::max())
                throw std::logic_error(
                    "dual_contour: a chunk owns more than 2^16 faces");
            chunk.triangles = nt;
            chunk.quads = nq;
        });
        std::size_t t = 0, u = 0;
        for (ChunkOffsets& chunk : chunks_) {
            chunk.first_triangle = t;
            chunk.first_quad = u;
            t += chunk.triangles;
            u += chunk.quads;
        }
        if (t > std::numeric_limits<std::uint32_t>::max() ||
            u > std::numeric_limits<std::uint32_t>::max())
            throw InvalidInput("dual_contour: more than 2^32 faces");
        triangle_total_ = t;
        quad_total_ = u;
    }

    Eigen::Vector3d to_world(const ActiveCell& c, const Eigen::Vector3d& p) const {
        return view_.to_world(Eigen::Vector3d(double(c.i), double(c.j),
                                              double(c.k)) + p);
    }

    // Cell-local positions of a cell's planned vertices.
    // Cell-local positions; where the exact surface piece of a cell has no
    // interior point (a sample at iso: {f = iso} meets the cell only in a
    // corner, edge or face), the vertex is placed on the symbolically
    // perturbed surface f = iso − ε instead, ε = kTieOffset·max|T|, i.e. the
    // tie convention "value = iso is positive" made geometric. Those
    // vertices are within ε/|∇f| of the exact surface and strictly inside
    // the cell, so neighbouring cells never share a position.
    void place(const CellWork& w, CellPlacement& out, Stats& st) const {
        auto& pos = out.pos;
        auto& is_tie = out.is_tie;
        // Whole-array assignment, not fill(): GCC 12 turns a bool fill into
        // a byte loop, 24 iterations per cell.
        is_tie = {};
        std::array<bool, kMaxCellVertices> failed{};
        place_exact(w, pos, failed, out.points, st);
        // A piece whose positive side holds only samples at iso bounds no
        // volume: flag its vertices so the mesh piece can be recognised.
        // (Every region holds a corner, so without a sample at iso there
        // is none.)
        std::array<bool, kMaxComponents> zero_volume{};
        const bool has_tie = std::any_of(w.values.begin(), w.values.end(),
                                         [](double x) { return x == 0.0; });
        for (int c = 0; has_tie && c < w.topo.component_count; ++c) {
            bool only_ties = true;
            for (int q = 0; q < 8; ++q)
                if (w.topo.corner_region[std::size_t(q)] ==
                        w.topo.components[std::size_t(c)].positive_region &&
                    w.values[std::size_t(q)] != 0.0)
                    only_ties = false;
            zero_volume[std::size_t(c)] = only_ties;
        }
        // Pending: vertices to place on the perturbed surface. Without a
        // sample at or near iso, those the exact surface could not give a
        // point inside the cell; in a cell with one, also every vertex
        // nearer its cell's boundary than tie_depth_ (float32 rounding would
        // put it on the boundary), and all of them if three of one component
        // lie on one line.
        const bool tie_like = has_tie || near_tie(w.values);
        // An embedded mesh's cones need every vertex inside its cell as the
        // file holds it: a surface passing nearer a sample than float32 can
        // resolve (iso 1/3 on float samples of 1/3: 1e-8 cells) is a tie
        // there too.
        const double shallow =
            tie_like || params_.embedded ? tie_depth_ : kTieDepth;
        const int n = w.plan.vertex_count;
        std::array<bool, kMaxCellVertices> pending{};
        for (int v = 0; v < n; ++v)
            pending[std::size_t(v)] =
                depth_inside(pos[std::size_t(v)]) < shallow ||
                failed[std::size_t(v)];
        std::array<VertexTriple, kMaxLineTriples> line{};
        // Straight segments in the surface also appear where iso is at (or
        // within rounding of) a saddle value, with no sample at iso.
        const int lines = n >= 3 ? collinear_triples(pos, w.plan, line) : 0;
        if (lines > 0) std::fill_n(pending.begin(), n, true);
        const auto needs_tie = [&](int v) { return pending[std::size_t(v)]; };
        bool any = false;
        for (int v = 0; v < n; ++v) {
            is_tie[std::size_t(v)] =
                zero_volume[std::size_t(w.plan.vertices[std::size_t(v)].component)];
            any |= needs_tie(v);
        }
        const auto failures = [&] {
            return std::size_t(std::count(failed.begin(), failed.begin() + n, true));
        };
        if (!any) {
            st.attachment_fallbacks += failures();
            return;
        }
        // Escalate ε, by factors of 10 from kTieOffset up to kTieOffsetMax,
        // while the perturbed cell keeps the tie topology, until every
        // pending vertex lies at least tie_depth_ inside its cell (and the
        // triples that were on one line are kTieLineSteps float32 steps off
        // it): then no float32 rounding of the written file can make two
        // vertices coincide or a face around them collapse. A pending vertex
        // takes its placement at the largest ε tried that found one, so the
        // smallest ε meeting the goal.
        //
        // The perturbation lowers the isovalue (iso − ε), which keeps a
        // sample at iso positive. A cell with no sample at iso but one just
        // below it (a near-tie, closer than ε) would change topology at the
        // first step; there ε raises it instead (iso + ε), away from that
        // sample, and nothing else in the cell changes sign.
        std::array<bool, kMaxCellVertices> placed{};
        bool met = false;
        // Without a sample at iso, if the first direction places nothing
        // (an isovalue just above a saddle value changes topology at once),
        // the other is tried.
        //
        // Pass −1 comes first: only the corners nearer iso than ε move, out
        // to ±ε, each keeping its sign (a sample at iso to +ε, iso − 0⁺).
        // No corner changes sign, so ε can grow past a sample just beside
        // iso (a tie at 0 next to samples of −1 and 11886). If that does
        // not meet the goal, its placements are undone and the whole cell
        // is shifted instead.
        const bool raised = !has_tie && near_tie_below(w.values);
        const auto pos0 = pos;
        const auto failed0 = failed;
        const auto is_tie0 = is_tie;
        for (int pass = -1; pass < (has_tie ? 1 : 2) && !met; ++pass) {
            if (pass == 0) pos = pos0, failed = failed0, is_tie = is_tie0, placed = {};
            if (pass == 1 && std::any_of(placed.begin(), placed.begin() + n,
                                         [](bool x) { return x; }))
                break;
            const double sign = (raised != (pass == 1)) ? -1.0 : 1.0;
            for (double rel = kTieOffset;
                 rel <= kTieOffsetMax * 1.0000001 && !met; rel *= 10) {
                CellWork p = w;
                const double eps = rel * value_scale(w.values);
                if (pass < 0) {
                    for (int c = 0; c < 8; ++c) {
                        const double x = w.values[std::size_t(c)];
                        if (x < eps && x > -eps)
                            p.corners.value[std::size_t(c)] =
                                w.corners.isovalue + (x < 0.0 ? -eps : eps);
                    }
                } else {
                    for (double& x : p.corners.value) x += sign * eps;
                }
                p.values = relative_values(p.corners);
                classify_cell(p.corners, p.topo);
                if (p.topo.component_count != w.topo.component_count ||
                    p.topo.corner_region != w.topo.corner_region ||
                    p.topo.edge_component != w.topo.edge_component ||
                    p.topo.loop_count != w.topo.loop_count)
                    break;
                std::array<Eigen::Vector3d, kMaxCellVertices> q{};
                std::array<bool, kMaxCellVertices> q_failed{};
                Stats ignored;
                place_exact(p, q, q_failed, out.points, ignored);
                met = true;
                for (int v = 0; v < n; ++v) {
                    if (!needs_tie(v)) continue;
                    const std::size_t u = std::size_t(v);
                    if (!q_failed[u] && depth_inside(q[u]) > 0.0) {
                        // A component point may move to any of its cut edges,
                        // an attachment only along its own.
                        const CellVertexSlot& slot = w.plan.vertices[u];
                        const std::uint16_t edges =
                            slot.role == CellVertexRole::Component
                                ? p.topo.components[std::size_t(slot.component)]
                                      .edge_mask
                            : slot.role == CellVertexRole::Attachment
                                ? std::uint16_t(1u << slot.edge)
                                : std::uint16_t(0);
                        if (depth_inside(q[u]) < tie_depth_ && edges != 0)
                            deepen_in_sliver(
                                p.values, trilinear_monomials(p.values), p.topo,
                                slot.component, edges, tie_depth_, q[u]);
                        placed[u] = true;
                        pos[u] = q[u];
                        failed[u] = false;
                        is_tie[u] = true;
                    }
                    met &= placed[u] && depth_inside(pos[u]) >= tie_depth_;
                }
                // The triples that were on one line must leave it by
                // kTieLineSteps float32 steps.
                for (int t = 0; t < lines; ++t) {
                    const VertexTriple& l = line[std::size_t(t)];
                    met &=
                        triangle_height(pos[std::size_t(l[0])],
                                        pos[std::size_t(l[1])],
                                        pos[std::size_t(l[2])]) >=
                        tie_depth_ * (kTieLineSteps / detail::kTieFloatSteps);
                }
            }
        }
        // A pending vertex that no ε placed keeps its exact position, too
        // near the boundary or on a line: it is shallow as well.
        for (int v = 0; v < n; ++v) {
            const bool tie = placed[std::size_t(v)];
            st.tie_vertices += tie;
            st.shallow_tie_vertices += tie ? !met : needs_tie(v);
        }
        st.attachment_fallbacks += failures();
    }

    // `failed[v]`: no point of v's component could be found for it; v then
    // holds a stand-in near the right place, off the surface. `pts`
    // receives the cell's points (the caller's, reused cell after cell).
    void place_exact(const CellWork& w,
                     std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
                     std::array<bool, kMaxCellVertices>& failed,
                     CellPoints& pts, Stats& st) const {
        failed = {};
        place_cell_points(w.corners, w.topo,
                          {.mode = params_.placement,
                           .cell = 0,
                           .fit_cone = params_.embedded,
                           .cone_min_depth = std::max(detail::kConeMinDepth, 2.0 * tie_depth_),
                           .spacing = view_.geometry.spacing_world},
                          pts);
        st.placement_fallbacks += std::size_t(pts.stats.projected_fallbacks +
                                              pts.stats.p6_fallbacks);
        st.cone_refits += std::size_t(pts.stats.cone_refits);
        const TrilinearMonomials m = trilinear_monomials(w.values);
        // Eigen vectors are not zeroed by {}: a component without a point
        // (possible on a perturbed tie cell) must read a defined stand-in
        // and be flagged failed, not take whatever the stack held.
        std::array<Eigen::Vector3d, kMaxComponents> anchor;
        anchor.fill(Eigen::Vector3d::Constant(0.5));
        std::array<bool, kMaxComponents> has_anchor{};
        // A cone-fit point is already deep enough for its cone.
        std::array<bool, kMaxComponents> anchor_fit{};
        for (int p = 0; p < pts.count; ++p) {
            const CellPoint& cp = pts.points[std::size_t(p)];
            if (cp.component < 0 || has_anchor[std::size_t(cp.component)])
                continue;
            anchor[std::size_t(cp.component)] = cp.p_local;
            has_anchor[std::size_t(cp.component)] = true;
            anchor_fit[std::size_t(cp.component)] = cp.is_cone_fit;
        }
        // Rings of multi-loop components, for their pillow centres.
        // (Computed on first use: it is rare, and the struct is 1 KB.)
        detail::Deferred<DiagonalCrossings> ring_of_cell;
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
            const int comp = s.component;
            switch (s.role) {
                case CellVertexRole::Component:
                    pos[std::size_t(v)] = anchor[std::size_t(comp)];
                    if (!has_anchor[std::size_t(comp)]) {
                        failed[std::size_t(v)] = true;
                        break;
                    }
                    if (!anchor_fit[std::size_t(comp)])
                        move_inside(w.values, m, w.topo, comp, pos[std::size_t(v)]);
                    break;
                case CellVertexRole::Front:
                case CellVertexRole::Back: {
                    const DiagonalCrossings& ring = ring_of_cell.get_or_build(
                        [&] { return diagonal_crossings(w.values, w.topo); });
                    // The two crossings of the component farthest apart:
                    // opposite sides of the tube.
                    int bi = -1, bj = -1;
                    double best = -1;
                    for (int a = 0; a < ring.count; ++a)
                        for (int b = a + 1; b < ring.count; ++b) {
                            const auto& pa = ring.crossings[std::size_t(a)];
                            const auto& pb = ring.crossings[std::size_t(b)];
                            if (pa.component != comp || pb.component != comp)
                                continue;
                            const double d =
                                (pa.p_local - pb.p_local).squaredNorm();
                            if (d > best) best = d, bi = a, bj = b;
                        }
                    if (bi < 0) {
                        failed[std::size_t(v)] = true;
                        pos[std::size_t(v)] = anchor[std::size_t(comp)];
                    } else {
                        pos[std::size_t(v)] =
                            ring.crossings[std::size_t(
                                               s.role == CellVertexRole::Front
                                                   ? bi
                                                   : bj)]
                                .p_local;
                    }
                    move_inside(w.values, m, w.topo, comp, pos[std::size_t(v)]);
                    break;
                }
                case CellVertexRole::Attachment:
                    break;
            }
        }
        // Centre vertices of different components can meet where a body or
        // face saddle lies exactly at iso (the components touch there): move
        // a later one to the deepest other point of its component.
        for (int v = 1; v < w.plan.vertex_count; ++v) {
            const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
            if (s.role == CellVertexRole::Attachment) continue;
            bool clash = false;
            for (int u = 0; u < v; ++u)
                clash |= w.plan.vertices[std::size_t(u)].role !=
                             CellVertexRole::Attachment &&
                         (pos[std::size_t(u)] - pos[std::size_t(v)]).norm() < kMinSeparation;
            if (!clash) continue;
            double best = -1.0;
            for_each_component_point(
                w.values, m, w.topo, s.component, {0.5, 0.35, 0.2, 0.1, 0.05},
                [&](const Eigen::Vector3d& y) {
                    bool free = true;
                    for (int u = 0; u < v; ++u)
                        free &= (pos[std::size_t(u)] - y).norm() >= kMinSeparation;
                    if (free && depth_inside(y) > best)
                        best = depth_inside(y), pos[std::size_t(v)] = y;
                });
            if (best < 0) failed[std::size_t(v)] = true;
        }
        // Attachments: the crossing of the cut edge moved into the cell. The
        // edge shrunk toward the cell centre by a fraction h is a segment
        // parallel to it; for h → 0 it meets the surface once, near the edge
        // crossing and on the same component, so h is halved until its root
        // has the component's two regions on its sides.
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
            if (s.role != CellVertexRole::Attachment) continue;
            const int e = s.edge;
            const Eigen::Vector3d p0 =
                corner_position(cube::kEdgeCorners[std::size_t(e)][0]);
            const Eigen::Vector3d p1 =
                corner_position(cube::kEdgeCorners[std::size_t(e)][1]);
            const Eigen::Vector3d centre(0.5, 0.5, 0.5);
            bool ok = false;
            // Thin features (a corner barely across iso) need h down to the
            // scale of the feature; 40 halvings reach 1e-13.
            // Vertices of one cell must not coincide (two attachments may
            // find the same point where the surface pinches toward a tie).
            const auto is_free = [&](const Eigen::Vector3d& y) {
                for (int u = 0; u < w.plan.vertex_count; ++u) {
                    if (u == v) continue;
                    const bool placed =
                        w.plan.vertices[std::size_t(u)].role !=
                            CellVertexRole::Attachment ||
                        u < v;
                    if (placed && (pos[std::size_t(u)] - y).norm() < kMinSeparation)
                        return false;
                }
                return true;
            };
            for (double h = 0.25; h > 1e-13 && !ok; h *= 0.5) {
                Eigen::Vector3d y;
                ok = root_on_shrunk_edge(w.values, m, w.topo, s.component, e,
                                         h, y) &&
                     is_free(y);
                if (ok) pos[std::size_t(v)] = y;
            }
            // A surface that meets the edge only at a corner (a sample at
            // iso) is not crossed by any parallel segment: take the point of
            // the component nearest to the edge crossing among the roots on
            // segments between its positive and negative corners.
            if (!ok) {
                const double t0 = w.values[std::size_t(
                                 cube::kEdgeCorners[std::size_t(e)][0])],
                             t1 = w.values[std::size_t(
                                 cube::kEdgeCorners[std::size_t(e)][1])];
                const Eigen::Vector3d x = p0 + t0 / (t0 - t1) * (p1 - p0);
                const CellComponent& cc =
                    w.topo.components[std::size_t(s.component)];
                double best = std::numeric_limits<double>::infinity();
                for (int qa = 0; qa < 8; ++qa) {
                    if (w.topo.corner_region[std::size_t(qa)] != cc.positive_region)
                        continue;
                    for (int qb = 0; qb < 8; ++qb) {
                        if (w.topo.corner_region[std::size_t(qb)] !=
                            cc.negative_region)
                            continue;
                        for (double h : {0.02, 0.1, 0.25}) {
                            const Eigen::Vector3d a =
                                corner_position(qa) +
                                h * (centre - corner_position(qa));
                            const Eigen::Vector3d b =
                                corner_position(qb) +
                                h * (centre - corner_position(qb));
                            Eigen::Vector3d y;
                            if (!root_on_component(w.values, m, w.topo,
                                                   s.component, a, b, y))
                                continue;
                            const double d = (y - x).squaredNorm();
                            if (d < best && depth_inside(y) > 0.0 &&
                                is_free(y)) {
                                best = d;
                                pos[std::size_t(v)] = y;
                                ok = true;
                            }
                        }
                    }
                }
            }
            // Last, for pieces only ε thin (ties under the perturbation):
            // from the edge's positive corner toward points between the
            // centre and its negative corner, distinct per edge.
            if (!ok) {
                const int c0 = cube::kEdgeCorners[std::size_t(e)][0];
                const int c1 = cube::kEdgeCorners[std::size_t(e)][1];
                const bool first_positive = w.values[std::size_t(c0)] >= 0.0;
                const Eigen::Vector3d pos_corner =
                    corner_position(first_positive ? c0 : c1);
                const Eigen::Vector3d neg_corner =
                    corner_position(first_positive ? c1 : c0);
                for (double f : {0.5, 0.25, 0.75, 0.0}) {
                    Eigen::Vector3d y;
                    const Eigen::Vector3d target = centre + f * (neg_corner - centre);
                    if (root_on_component(w.values, m, w.topo, s.component,
                                          pos_corner, target, y) &&
                        depth_inside(y) > 0.0 && is_free(y)) {
                        pos[std::size_t(v)] = y;
                        ok = true;
                        break;
                    }
                }
            }
            if (!ok) {
                failed[std::size_t(v)] = true;
                const double t0 = w.values[std::size_t(
                                 cube::kEdgeCorners[std::size_t(e)][0])],
                             t1 = w.values[std::size_t(
                                 cube::kEdgeCorners[std::size_t(e)][1])];
                const Eigen::Vector3d x = p0 + t0 / (t0 - t1) * (p1 - p0);
                pos[std::size_t(v)] = x + 1e-3 * (centre - x);
            }
        }
        reshape_fans(w, m, pos);
    }

    // Smallest area / (longest side)² over the fan triangles of a split
    // one-loop component with centre position c.
    static double worst_fan_shape(const CellTopology& topo, const CellLoop& loop,
                                  const CellVertexPlan& plan,
                                  const std::array<Eigen::Vector3d,
                                                   kMaxCellVertices>& pos,
                                  const Eigen::Vector3d& c) {
        (void)topo;
        double worst = std::numeric_limits<double>::infinity();
        for (int i = 0; i < loop.edge_count; ++i) {
            const Eigen::Vector3d& a = pos[std::size_t(
                plan.edge_vertex[std::size_t(loop.edges[std::size_t(i)])])];
            const Eigen::Vector3d& b = pos[std::size_t(plan.edge_vertex[std::size_t(
                loop.edges[std::size_t((i + 1) % loop.edge_count)])])];
            const double longest2 = std::max(
                {(a - b).squaredNorm(), (a - c).squaredNorm(), (b - c).squaredNorm()});
            const double area = 0.5 * (a - c).cross(b - c).norm();
            worst = std::min(worst, longest2 > 0 ? area / longest2 : 0.0);
        }
        return worst;
    }

    // Where the surface contains a line through the fan centre (symmetric
    // ties), centre and attachments can be collinear; then pick the point of
    // the component that makes the best-shaped fan.
    void reshape_fans(const CellWork& w, const TrilinearMonomials& m,
                      std::array<Eigen::Vector3d, kMaxCellVertices>& pos) const {
        constexpr double kFlatFan = 1e-6;  // area / longest² of a fan triangle
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
            if (s.role != CellVertexRole::Component) continue;
            const CellComponent& cc = w.topo.components[std::size_t(s.component)];
            if (cc.loop_count != 1) continue;
            const CellLoop& loop = w.topo.loops[std::size_t(cc.loops[0])];
            if (w.plan.edge_vertex[std::size_t(loop.edges[0])] == v) continue;  // simple
            double best = worst_fan_shape(w.topo, loop, w.plan, pos, pos[std::size_t(v)]);
            if (best >= kFlatFan) continue;
            for_each_component_point(
                w.values, m, w.topo, s.component, {0.5, 0.4, 0.3, 0.2},
                [&](const Eigen::Vector3d& y) {
                    const double shape =
                        worst_fan_shape(w.topo, loop, w.plan, pos, y);
                    if (shape > best) best = shape, pos[std::size_t(v)] = y;
                });
        }
    }

    // Orientation agreement of a split component's inner faces with the
    // field: the smallest cos(normal, −∇f) over its triangles (1 is ideal,
    // < 0 means a fan triangle is folded over).
    static double inner_face_agreement(const CellWork& w,
                                       const TrilinearMonomials& m,
                                       const std::array<Eigen::Vector3d,
                                                        kMaxCellVertices>& pos,
                                       int component) {
        double worst = 1.0;
        for (int t = 0; t < w.plan.triangle_count; ++t) {
            const auto& tri = w.plan.triangles[std::size_t(t)];
            if (w.plan.vertices[std::size_t(tri[0])].component != component)
                continue;
            const Eigen::Vector3d& a = pos[std::size_t(tri[0])];
            const Eigen::Vector3d& b = pos[std::size_t(tri[1])];
            const Eigen::Vector3d& c = pos[std::size_t(tri[2])];
            // A flat triangle (a centre moved onto a line through two
            // attachments, as a straight segment of the surface allows) is
            // as bad as a folded one: its normal is rounding.
            if (triangle_height(a, b, c) < kMinSeparation) return -1.0;
            const Eigen::Vector3d n = (b - a).cross(c - a);
            const Eigen::Vector3d g = -trilinear_gradient(m, (a + b + c) / 3.0);
            const double d = n.norm() * g.norm();
            worst = std::min(worst, d > 0 ? n.dot(g) / d : -1.0);
        }
        return worst;
    }

    // Fans and pillows of split components (saddle-shaped sheets of 3.2,
    // 6.2 and the tunnels) fold over when their centre sits badly: move a
    // centre to the point of its component, among the roots on segments
    // parallel to its cut edges, that best aligns the inner faces with
    // −∇f. Topology is untouched (same faces, another point on the same
    // component, still exact).
    void unfold_inner_faces(CellWork& w,
                            std::array<Eigen::Vector3d, kMaxCellVertices>& pos) const {
        if (w.plan.split_components == 0) return;
        constexpr double kGoodAgreement = 0.3;  // cos of ~73°
        const TrilinearMonomials m = trilinear_monomials(w.values);
        for (int v = 0; v < w.plan.vertex_count; ++v) {
            const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
            if (s.role == CellVertexRole::Attachment) continue;
            // Simple components have no inner faces.
            bool split = false;
            for (int u = 0; u < w.plan.vertex_count; ++u)
                split |= w.plan.vertices[std::size_t(u)].component == s.component &&
                         w.plan.vertices[std::size_t(u)].role ==
                             CellVertexRole::Attachment;
            if (!split) continue;
            double best = inner_face_agreement(w, m, pos, s.component);
            if (best >= kGoodAgreement) continue;
            Eigen::Vector3d chosen = pos[std::size_t(v)];
            for_each_component_point(
                w.values, m, w.topo, s.component, {0.5, 0.4, 0.3, 0.2},
                [&](const Eigen::Vector3d& y) {
                    bool free = depth_inside(y) >= kMinDepth;
                    for (int u = 0; u < w.plan.vertex_count && free; ++u)
                        free = u == v ||
                               (pos[std::size_t(u)] - y).norm() >= kMinSeparation;
                    if (!free) return;
                    pos[std::size_t(v)] = y;
                    build_inner_faces(w.topo, pos, w.plan);
                    const double a = inner_face_agreement(w, m, pos, s.component);
                    if (a > best) best = a, chosen = y;
                });
            pos[std::size_t(v)] = chosen;
            build_inner_faces(w.topo, pos, w.plan);
        }
    }

    // Positions (cell-local) and inner faces of a classified cell.
    // Embedded meshes: whether two triangles of the cell's pillows cross, at
    // the coordinates they will be written with (float32 world). A
    // connector, the edge between two loops' crossings, can lie on a face
    // only where the face holds two contour segments: there both cells'
    // triangles meet it only along the two chords, which it does not cross;
    // it may lie on a low face only when the cell across holds no tube
    // (true otherwise), so that two tubes never share one.
    // Whether the cell across face f of c holds a multi-loop component.
    bool tube_across(const ActiveCell& c, int f) const {
        long i = c.i, j = c.j, k = c.k;
        (f / 2 == 0 ? i : f / 2 == 1 ? j : k) += (f % 2) ? 1 : -1;
        if (!grid_.contains(i, j, k)) return false;
        CellCorners corners;
        load(i, j, k, corners);
        const CellTopology topo = classify_cell(corners);
        for (int q = 0; q < topo.component_count; ++q)
            if (topo.components[std::size_t(q)].loop_count > 1) return true;
        return false;
    }

    // Whether cut edges e and f are joined by a contour segment on face g.
    static bool is_segment(const CellTopology& topo, int g, int e, int f) {
        for (int l = 0; l < topo.loop_count; ++l) {
            const CellLoop& loop = topo.loops[std::size_t(l)];
            for (int i = 0; i < loop.edge_count; ++i) {
                const int a = loop.edges[std::size_t(i)];
                const int b = loop.edges[std::size_t((i + 1) % loop.edge_count)];
                if (loop.faces[std::size_t(i)] == g &&
                    ((a == e && b == f) || (a == f && b == e)))
                    return true;
            }
        }
        return false;
    }

    // Pillow triangles plus one chord triangle per cut edge.
    static constexpr int kMaxCellTriangles = kMaxInnerTriangles + 12;

    bool pillows_cross(const ActiveCell& c, const CellWork& w,
                       const std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
                       const std::array<Eigen::Vector3d, 12>& crossing) const {
        const CellVertexPlan& plan = w.plan;
        // A connector on one of the cell's low faces: the cell across it may
        // be a tube that chose the same edge (one edge, four triangles).
        for (int t = 0; t < plan.triangle_count; ++t)
            for (int q = 0; q < 3; ++q) {
                const int x = plan.triangles[std::size_t(t)][std::size_t(q)];
                const int y = plan.triangles[std::size_t(t)][std::size_t((q + 1) % 3)];
                if (x < kEdgePoint || y < kEdgePoint) continue;
                const auto fx = edge_faces(x - kEdgePoint), fy = edge_faces(y - kEdgePoint);
                for (int f : fx)
                    if (f % 2 == 0 && (f == fy[0] || f == fy[1]) &&
                        !is_segment(w.topo, f, x - kEdgePoint, y - kEdgePoint) &&
                        tube_across(c, f))
                        return true;
            }
        // The cell's triangles: its pillows, and in a cell with several
        // vertices the chord cones of its one-loop components.
        std::array<std::array<std::int8_t, 3>, kMaxCellTriangles> ids;
        int count = 0;
        for (int t = 0; t < plan.triangle_count; ++t)
            ids[std::size_t(count++)] = plan.triangles[std::size_t(t)];
        if (plan.vertex_count > 1)
            for (int v = 0; v < plan.vertex_count; ++v) {
                const CellVertexSlot& slot = plan.vertices[std::size_t(v)];
                if (slot.role != CellVertexRole::Component) continue;
                const CellComponent& comp =
                    w.topo.components[std::size_t(slot.component)];
                const CellLoop& loop = w.topo.loops[std::size_t(comp.loops[0])];
                for (int i = 0; i < loop.edge_count; ++i)
                    ids[std::size_t(count++)] = {
                        std::int8_t(v),
                        std::int8_t(kEdgePoint + loop.edges[std::size_t(i)]),
                        std::int8_t(kEdgePoint +
                                    loop.edges[std::size_t((i + 1) % loop.edge_count)])};
            }
        // World coordinates as they are and as float32 files hold them.
        for (int pass = 0; pass < 2; ++pass) {
            std::array<std::array<Eigen::Vector3d, 3>, kMaxCellTriangles> tri;
            for (int t = 0; t < count; ++t)
                for (int q = 0; q < 3; ++q) {
                    const int id = ids[std::size_t(t)][std::size_t(q)];
                    const Eigen::Vector3d x = to_world(
                        c, id >= kEdgePoint ? crossing[std::size_t(id - kEdgePoint)]
                                            : pos[std::size_t(id)]);
                    if (pass == 1)
                        tri[std::size_t(t)][std::size_t(q)] = detail::rounded_to_float32(x);
                    else
                        tri[std::size_t(t)][std::size_t(q)] = x;
                }
            for (int t = 0; t < count; ++t)
                for (int u = 0; u < t; ++u) {
                    const auto& a = ids[std::size_t(t)];
                    const auto& b = ids[std::size_t(u)];
                    std::array<int, 3> shared{-1, -1, -1};
                    for (int i = 0; i < 3; ++i)
                        for (int j = 0; j < 3; ++j)
                            if (a[std::size_t(i)] == b[std::size_t(j)])
                                shared[std::size_t(i)] = j;
                    if (triangles_intersect(tri[std::size_t(t)],
                                            tri[std::size_t(u)], shared))
                        return true;
                }
        }
        return false;
    }

    // Embedded meshes: moves the front and back centres of a cell whose
    // pillows cross to the first pair of points of their component, from
    // its diagonal crossings and the roots beside its cut edges, farthest
    // apart first, that makes them embedded. At a near-tie the exact tube
    // can be squeezed against the corners: then the points come from the
    // field with the corners nearer iso than ε moved out to ±ε (the tie
    // ladder's first pass, ε = 1e-8 … 1e-3·max|T|, the topology kept), and
    // the centres are tie vertices (`moved_to_ties`). False if none does.
    bool untangle_pillows(const ActiveCell& c, CellWork& w,
                          std::array<Eigen::Vector3d, kMaxCellVertices>& pos,
                          const std::array<Eigen::Vector3d, 12>& crossing,
                          int& moved_to_ties) const {
        const auto try_field = [&](const CellValues& values,
                                   const CellTopology& topo) {
            const TrilinearMonomials m = trilinear_monomials(values);
            const DiagonalCrossings ring = diagonal_crossings(values, topo);
            // One-loop components' vertices (cells with several): each in
            // turn to the first of its component's points, deepest first,
            // that leaves no crossing, if the cell still has one.
            for (int v = 0; v < w.plan.vertex_count; ++v) {
                const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
                if (s.role != CellVertexRole::Component) continue;
                if (!pillows_cross(c, w, pos, crossing)) return true;
                constexpr int kMaxCandidates = 24;
                std::array<std::pair<double, Eigen::Vector3d>, kMaxCandidates> cand;
                int n = 0;
                const auto offer = [&](const Eigen::Vector3d& y) {
                    if (n == kMaxCandidates || depth_inside(y) < tie_depth_) return;
                    cand[std::size_t(n++)] = {-depth_inside(y), y};
                };
                for (int q = 0; q < ring.count; ++q)
                    if (ring.crossings[std::size_t(q)].component == s.component)
                        offer(ring.crossings[std::size_t(q)].p_local);
                for_each_component_point(values, m, topo, s.component,
                                         {0.5, 0.3, 0.15}, offer);
                std::stable_sort(cand.begin(), cand.begin() + n,
                                 [](const auto& a, const auto& b) {
                                     return a.first < b.first;
                                 });
                const Eigen::Vector3d kept = pos[std::size_t(v)];
                bool done = false;
                for (int q = 0; q < n && !done; ++q) {
                    pos[std::size_t(v)] = cand[std::size_t(q)].second;
                    done = !pillows_cross(c, w, pos, crossing);
                }
                if (!done) pos[std::size_t(v)] = kept;
            }
            for (int v = 0; v < w.plan.vertex_count; ++v) {
                const CellVertexSlot& s = w.plan.vertices[std::size_t(v)];
                if (s.role != CellVertexRole::Front) continue;
                const int back = v + 1;  // plan order: front, then back
                constexpr int kMaxCandidates = 24;
                std::array<Eigen::Vector3d, kMaxCandidates> cand;
                int n = 0;
                const auto offer = [&](const Eigen::Vector3d& y) {
                    if (n == kMaxCandidates || depth_inside(y) < tie_depth_) return;
                    for (int q = 0; q < n; ++q)
                        if ((cand[std::size_t(q)] - y).norm() < 1e-3) return;
                    cand[std::size_t(n++)] = y;
                };
                for (int q = 0; q < ring.count; ++q)
                    if (ring.crossings[std::size_t(q)].component == s.component)
                        offer(ring.crossings[std::size_t(q)].p_local);
                for_each_component_point(values, m, topo, s.component,
                                         {0.5, 0.3, 0.15}, offer);
                std::array<std::pair<double, int>, kMaxCandidates * kMaxCandidates>
                    order;
                int pairs = 0;
                for (int a = 0; a < n; ++a)
                    for (int b = 0; b < n; ++b)
                        if (a != b)
                            order[std::size_t(pairs++)] = {
                                -(cand[std::size_t(a)] - cand[std::size_t(b)])
                                     .squaredNorm(),
                                a * kMaxCandidates + b};
                std::sort(order.begin(), order.begin() + pairs);
                bool done = false;
                for (int q = 0; q < pairs && !done; ++q) {
                    const int a = order[std::size_t(q)].second / kMaxCandidates;
                    const int b = order[std::size_t(q)].second % kMaxCandidates;
                    pos[std::size_t(v)] = cand[std::size_t(a)];
                    pos[std::size_t(back)] = cand[std::size_t(b)];
                    build_inner_faces(w.topo, pos, w.plan, &crossing);
                    done = !pillows_cross(c, w, pos, crossing);
                }
                if (!done) return false;
            }
            return !pillows_cross(c, w, pos, crossing);
        };
        if (try_field(w.values, w.topo)) return true;
        const double scale = value_scale(w.values);
        for (double rel = kTieOffset; rel <= kTieOffsetMax * 1.0000001; rel *= 10) {
            const double eps = rel * scale;
            CellWork p = w;
            bool moved = false;
            for (int q = 0; q < 8; ++q) {
                const double x = w.values[std::size_t(q)];
                if (x < eps && x > -eps) {
                    p.corners.value[std::size_t(q)] =
                        w.corners.isovalue + (x < 0.0 ? -eps : eps);
                    moved = true;
                }
            }
            if (!moved) continue;
            p.values = relative_values(p.corners);
            classify_cell(p.corners, p.topo);
            if (p.topo.component_count != w.topo.component_count ||
                p.topo.corner_region != w.topo.corner_region ||
                p.topo.edge_component != w.topo.edge_component ||
                p.topo.loop_count != w.topo.loop_count)
                break;
            if (try_field(p.values, p.topo)) {
                moved_to_ties = w.plan.vertex_count;
                return true;
            }
        }
        return false;
    }

    void place_cell(const ActiveCell& c, CellWork& w, CellPlacement& out,
                    Stats& st) const {
        place(w, out, st);
        auto& pos = out.pos;
        const auto& is_tie = out.is_tie;
        if (params_.embedded) {
            // Pillows run over the edge crossings; nothing else is inner.
            // A cell with several vertices has its cones and pillows checked
            // against each other.
            if (w.plan.split_components == 0) w.plan.triangle_count = 0;
            if (w.plan.split_components > 0 || w.plan.vertex_count > 1) {
                std::array<Eigen::Vector3d, 12> crossing{};
                for (unsigned left = w.topo.cut_edges; left != 0; left &= left - 1) {
                    const int e = std::countr_zero(left);
                    bool clamped = false;
                    crossing[std::size_t(e)] = edge_crossing(w.values, e, clamped);
                }
                if (w.plan.split_components > 0)
                    build_inner_faces(w.topo, pos, w.plan, &crossing);
                if (pillows_cross(c, w, pos, crossing)) {
                    const auto kept = pos;
                    ++st.tangled_pillows;
                    int moved_to_ties = 0;
                    const bool untangled = untangle_pillows(c, w, pos, crossing,
                                                            moved_to_ties);
                    st.tie_vertices += std::size_t(moved_to_ties);
                    if (!untangled) {
                        ++st.tangled_pillows_left;
                        pos = kept;
                        if (w.plan.split_components > 0)
                            build_inner_faces(w.topo, pos, w.plan, &crossing);
                    }
                }
            }
            st.inner_triangles += w.plan.triangle_count;
            st.inconsistent_loops += w.plan.inconsistent_loops;
            return;
        }
        build_inner_faces(w.topo, pos, w.plan);
        // Cells touching a tie keep their placement: its vertices were
        // chosen to stay apart at the ε scale.
        if (std::none_of(is_tie.begin(),
                         is_tie.begin() + w.plan.vertex_count,
                         [](bool x) { return x; }) &&
            std::none_of(w.values.begin(), w.values.end(),
                         [](double x) { return x == 0.0; }))
            unfold_inner_faces(w, pos);
        st.inner_triangles += w.plan.triangle_count;
        st.inconsistent_loops += w.plan.inconsistent_loops;
    }

    // The crossing on cut edge e of a cell with relative values `t`,
    // cell-local: exact (f is linear along the edge), kept tie_depth_ off
    // the edge's ends so that the crossings around a sample at iso stay
    // apart (as the box crossings are); `clamped` says it was moved.
    Eigen::Vector3d edge_crossing(const CellValues& t, int e,
                                  bool& clamped) const {
        const auto& ends = cube::kEdgeCorners[std::size_t(e)];
        const double t0 = t[std::size_t(ends[0])], t1 = t[std::size_t(ends[1])];
        const double x = t0 / (t0 - t1);
        const double y = std::clamp(x, tie_depth_, 1.0 - tie_depth_);
        clamped = y != x;
        const auto& o = cube::kCornerOffset[std::size_t(ends[0])];
        Eigen::Vector3d p{double(o[0]), double(o[1]), double(o[2])};
        p[cube::kEdgeAxis[std::size_t(e)]] += y;
        return p;
    }

    // Embedded meshes: the crossings of the cut edges c owns.
    void write_edge_points(const ActiveCell& c, const CellWork& w,
                           IndexedMesh& mesh, Stats& st) {
        std::size_t at = std::size_t(c.first_vertex) + c.vertex_count;
        for (unsigned left = owned_edge_points(c); left != 0; left &= left - 1) {
            const int e = std::countr_zero(left);
            bool clamped = false;
            mesh.points_world[at] = to_world(c, edge_crossing(w.values, e, clamped));
            st.tie_vertices += clamped;
            ++st.edge_points;
            suspect_[at] = 0;
            if (!vertex_edge_.empty()) {
                const auto& o = cube::kCornerOffset[std::size_t(
                    cube::kEdgeCorners[std::size_t(e)][0])];
                vertex_edge_[at] = edge_id(c.i + o[0], c.j + o[1], c.k + o[2],
                                           cube::kEdgeAxis[std::size_t(e)]);
            }
            ++at;
        }
    }

    // 5. Write vertices and faces at their offsets.
    Stats fill(DualContourResult& out) {
        IndexedMesh& mesh = out.mesh;
        if (ws_) {
            move_emptied(mesh.points_world, ws_->points);
            move_emptied(mesh.triangles, ws_->triangles);
            move_emptied(mesh.quads, ws_->quads);
        }
        const std::size_t vertices = cell_vertices_ + boundary_keys_.size();
        detail::resize_on_huge_pages(mesh.points_world, vertices);
        // In triangle mode the quad split appends two per quad: room for
        // them now, so that it neither reallocates nor copies.
        detail::reserve_on_huge_pages(
            mesh.triangles, triangle_total_ + (params_.faces == FaceKind::Triangles
                                                   ? 2 * quad_total_
                                                   : 0));
        detail::resize_on_huge_pages(mesh.triangles, triangle_total_);
        detail::resize_on_huge_pages(mesh.quads, quad_total_);
        if (params_.embedded) detail::resize_on_huge_pages(diamonds_, quad_total_);
        detail::resize_on_huge_pages(suspect_, vertices);
        if (params_.record_vertex_cells) {
            detail::resize_on_huge_pages(vertex_cell_, vertices);
            std::fill(vertex_cell_.begin(), vertex_cell_.end(), kNoCell);
            if (params_.embedded) vertex_edge_.assign(vertices, kNoEdge);
        }
        // Chunk q is cells [q·grain, (q+1)·grain); each cell is classified
        // again (cheaper than keeping every placed vertex from the planning
        // pass: that buffer was the largest allocation after the volume).
        Stats s = parallel_reduce(
            params_.policy, chunks_.size(), 1, Stats{},
            [&](std::size_t b, std::size_t e) {
                Stats st;
                CellWork w;
                CellPlacement placed;
                const auto& pos = placed.pos;
                const auto& is_tie = placed.is_tie;
                const auto& sign_only = sign_determined_summaries();
                for (std::size_t q = b; q < e; ++q) {
                    const ChunkOffsets& chunk = chunks_[q];
                    const std::size_t c0 = q * kCellGrain;
                    const std::size_t c1 =
                        std::min(c0 + kCellGrain, cells_.size());
                    Neighbours near(*this);
                    // The chunk's general cells in list order, as the plan
                    // pass kept them.
                    const CellTopology* kept = kept_topology_[q].data();
                    for (std::size_t x = c0; x < c1; ++x) {
                        const ActiveCell& c = cells_[x];
                        classify(c, w,
                                 sign_only[c.sign_case].valid ? nullptr : kept++);
                        place_cell(c, w, placed, st);
                        if (w.plan.triangle_count != c.inner_count ||
                            w.plan.vertex_count != c.vertex_count ||
                            w.topo.sign_case != c.sign_case)
                            throw std::logic_error(
                                "dual_contour: a cell's placement differs "
                                "from its plan");
                        for (unsigned left = kCutEdges[c.sign_case];
                             left != 0; left &= left - 1) {
                            const int e = std::countr_zero(left);
                            if (w.plan.edge_vertex[std::size_t(e)] !=
                                c.edge_vertex(e))
                                throw std::logic_error(
                                    "dual_contour: a cell's edge vertices "
                                    "differ from its plan");
                        }
                        for (int v = 0; v < w.plan.vertex_count; ++v) {
                            const std::size_t at =
                                c.first_vertex + std::size_t(v);
                            mesh.points_world[at] =
                                to_world(c, pos[std::size_t(v)]);
                            suspect_[at] =
                                is_tie[std::size_t(v)]
                                    ? kTieVertex
                                    : std::uint8_t(depth_inside(
                                                       pos[std::size_t(v)]) <
                                                   kWeldDepth);
                            if (params_.record_vertex_cells)
                                vertex_cell_[at] = cell_id(c);
                        }
                        std::size_t t = chunk.first_triangle + c.first_triangle;
                        std::size_t u = chunk.first_quad + c.first_quad;
                        if (params_.embedded) {
                            write_edge_points(c, w, mesh, st);
                            for_each_embedded_face<true>(
                                c, w.plan.triangles.data(), near,
                                [&](const std::uint32_t* v, int n,
                                    const Diamond* d) {
                                    if (n == 3) {
                                        mesh.triangles[t++] = {v[0], v[1], v[2]};
                                    } else {
                                        diamonds_[u] = *d;
                                        mesh.quads[u++] = {v[0], v[1], v[2], v[3]};
                                    }
                                });
                        } else
                        for_each_face<true>(
                            c, w.plan.triangles.data(), near,
                            [&](const std::uint32_t* v, int n, bool is_fill) {
                                st.fill_polygons += is_fill;
                                if (n == 3)
                                    mesh.triangles[t++] = {v[0], v[1], v[2]};
                                else
                                    mesh.quads[u++] = {v[0], v[1], v[2], v[3]};
                            });
                        if (x + 1 == c1 &&
                            (t != chunk.first_triangle + chunk.triangles ||
                             u != chunk.first_quad + chunk.quads))
                            throw std::logic_error(
                                "dual_contour: a chunk's faces differ from "
                                "its count");
                    }
                }
                return st;
            },
            [](Stats a, const Stats& b) { return a += b; });
        // The face passes are done: release the list before the clean-up.
        put_back(cells_, slot(&Buffers::cells));
        put_back(chunks_, slot(&Buffers::chunks));
        if (ws_)
            ws_->kept_topology = std::exchange(kept_topology_, {});
        else
            kept_topology_ = decltype(kept_topology_)();
        put_back(row_offset_, slot(&Buffers::row_offset));
        // Box crossings (serial: O(n²) edges at most).
        for (std::size_t b = 0; b < boundary_keys_.size(); ++b) {
            const std::uint64_t key = boundary_keys_[b];
            const int axis = int(key % 3);
            const std::uint64_t lin = key / 3;
            const long i = long(lin % std::uint64_t(sampler_.nx));
            const long j = long((lin / std::uint64_t(sampler_.nx)) %
                                std::uint64_t(sampler_.ny));
            const long k = long(lin / (std::uint64_t(sampler_.nx) *
                                       std::uint64_t(sampler_.ny)));
            const double v0 = sampler_(i, j, k) - params_.isovalue;
            const double v1 = sampler_(i + (axis == 0), j + (axis == 1),
                                       k + (axis == 2)) -
                              params_.isovalue;
            Eigen::Vector3d p{double(i), double(j), double(k)};
            const double tb = v0 / (v0 - v1);
            // At a sample equal to iso (tb = 0 or 1) the perturbed field's
            // crossing lies just off the sample, toward the negative end:
            // kept tie_depth_ off it, so that the crossings on the box
            // edges around that sample do not all land on it (counted as
            // tie vertices: |f − iso| ≤ tie_depth_·|v0 − v1| there).
            const double t = std::clamp(tb, tie_depth_, 1.0 - tie_depth_);
            s.tie_vertices += t != tb;
            p[axis] += t;
            mesh.points_world[cell_vertices_ + b] = view_.to_world(p);
            suspect_[cell_vertices_ + b] = tb == 0.0 || tb == 1.0;
            if (!vertex_edge_.empty())
                vertex_edge_[cell_vertices_ + b] = edge_id(i, j, k, axis);
        }
        return s;
    }

    // Embedded meshes: each diamond quad (X, p1, Y, p0) of the fill splits
    // along its dual edge X–Y only where that edge crosses the diamond's
    // face at least tie_depth_ (cell units) inside it, as the coordinates
    // will be written (float32), and its triangles have the larger smallest
    // angle; else along its chord p1–p0, which lies on the face (both are
    // embedded: docs/self-intersections.md). In quad mode a quad whose dual
    // edge qualifies stays a quad: either split of it is embedded.
    void split_diamonds(IndexedMesh& mesh, DualContourStats& st) {
        const auto& P = mesh.points_world;
        const Eigen::Vector3d origin = view_.geometry.origin_world;
        const Eigen::Vector3d spacing = view_.geometry.spacing_world;
        const auto grid = [&](std::uint32_t v) {
            return Eigen::Vector3d(
                (detail::rounded_to_float32(P[v]) - origin).cwiseQuotient(spacing));
        };
        enum : std::uint8_t { kChord, kDual, kKeep };
        const std::size_t n = mesh.quads.size();
        std::vector<std::uint8_t> split(n);
        // Diamonds handed to one task: two roundings, a crossing and the
        // angles of four triangles each.
        constexpr std::size_t kGrain = 4096;
        parallel_for(params_.policy, n, kGrain, [&](std::size_t b, std::size_t e) {
            for (std::size_t q = b; q < e; ++q) {
                const auto& v = mesh.quads[q];
                const Diamond& d = diamonds_[q];
                bool dual = false;
                if (!d.chord_only) {
                    const Eigen::Vector3d x = grid(v[0]), y = grid(v[2]);
                    const int a = d.axis, u = (a + 1) % 3, w = (a + 2) % 3;
                    const long cell[3] = {d.i, d.j, d.k};
                    const double plane = double(cell[a] + 1);
                    const double t = (plane - x[a]) / (y[a] - x[a]);
                    const Eigen::Vector3d p = x + t * (y - x);
                    const double m = tie_depth_;
                    dual = t > 0 && t < 1 && p[u] > double(cell[u]) + m &&
                           p[u] < double(cell[u] + 1) - m &&
                           p[w] > double(cell[w]) + m &&
                           p[w] < double(cell[w] + 1) - m;
                }
                split[q] = !dual ? kChord
                           : params_.faces == FaceKind::Quads ? kKeep
                           : splits_along_ac(P[v[0]], P[v[1]], P[v[2]], P[v[3]])
                               ? kDual
                               : kChord;
            }
        });
        const auto write = [&](std::size_t q, std::array<std::uint32_t, 3>* t) {
            const auto& v = mesh.quads[q];
            if (split[q] == kDual) {
                t[0] = {v[0], v[1], v[2]};
                t[1] = {v[0], v[2], v[3]};
            } else {
                t[0] = {v[1], v[2], v[3]};
                t[1] = {v[3], v[0], v[1]};
            }
        };
        const std::size_t first = mesh.triangles.size();
        if (params_.faces == FaceKind::Triangles) {
            mesh.triangles.resize(first + 2 * n);
            parallel_for(params_.policy, n, kGrain, [&](std::size_t b, std::size_t e) {
                for (std::size_t q = b; q < e; ++q)
                    write(q, &mesh.triangles[first + 2 * q]);
            });
            mesh.quads.clear();
        } else {
            std::size_t kept = 0;  // quads stay in place, compacted
            for (std::size_t q = 0; q < n; ++q) {
                if (split[q] == kKeep) {
                    mesh.quads[kept++] = mesh.quads[q];
                    continue;
                }
                mesh.triangles.resize(mesh.triangles.size() + 2);
                write(q, &mesh.triangles[mesh.triangles.size() - 2]);
            }
            mesh.quads.resize(kept);
        }
        st.chord_diamonds = std::size_t(std::count(split.begin(), split.end(), kChord));
        diamonds_ = {};
    }

    // Tie clean-up, welding, the quad split and the stats.
    void finish(DualContourResult& out, const Stats& s) {
        IndexedMesh& mesh = out.mesh;
        auto& st = out.stats;
        st.zero_volume_components = count_tie_only_components(mesh);
        if (params_.embedded) split_diamonds(mesh, st);
        st.welded_vertices = weld_coincident(mesh, st.dropped_faces);
        if (params_.faces == FaceKind::Triangles && !params_.embedded) {
            auto quads = std::exchange(mesh.quads, {});
            append_split_quads(mesh.points_world, quads, mesh.triangles,
                               params_.policy);
            put_back(quads, slot(&Buffers::quads));
        }
        out.vertex_cell = std::move(vertex_cell_);
        out.vertex_edge = std::move(vertex_edge_);
        st.inner_triangles = s.inner_triangles;
        st.fill_polygons = s.fill_polygons;
        st.attachment_fallbacks = s.attachment_fallbacks;
        st.placement_fallbacks = s.placement_fallbacks;
        st.inconsistent_loops = s.inconsistent_loops;
        st.tie_vertices = s.tie_vertices;
        st.shallow_tie_vertices = s.shallow_tie_vertices;
        st.edge_points = s.edge_points;
        st.tangled_pillows = s.tangled_pillows;
        st.tangled_pillows_left = s.tangled_pillows_left;
        st.cone_refits = s.cone_refits;
        st.vertices = mesh.points_world.size();
        st.boundary_vertices = boundary_keys_.size();
        st.triangles = mesh.triangles.size();
        st.quads = mesh.quads.size();
    }

    VolumeView view_;
    DualContourParams params_;
    double tie_depth_ = 0;  // cell units
    Sampler<T> sampler_;
    detail::SampleSign<T> sign_;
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

    // Keeps the vertices referenced by `tris`/`quads`, in order, and remaps.
    void compact(IndexedMesh& mesh,
                        std::vector<std::array<std::uint32_t, 3>>& tris,
                        std::vector<std::array<std::uint32_t, 4>>& quads,
                        std::vector<std::uint8_t>* flags) {
        const auto& P = mesh.points_world;
        std::vector<std::uint32_t> remap(P.size(), 0);
        std::vector<std::uint8_t> used(P.size(), 0);
        for (const auto& t : tris)
            for (auto x : t) used[x] = 1;
        for (const auto& q : quads)
            for (auto x : q) used[x] = 1;
        std::vector<Eigen::Vector3d> points;
        std::vector<std::uint8_t> kept_flags;
        std::vector<std::int64_t> kept_cells, kept_edges;
        for (std::size_t i = 0; i < P.size(); ++i)
            if (used[i]) {
                remap[i] = std::uint32_t(points.size());
                points.push_back(P[i]);
                if (flags) kept_flags.push_back((*flags)[i]);
                if (!vertex_cell_.empty()) kept_cells.push_back(vertex_cell_[i]);
                if (!vertex_edge_.empty()) kept_edges.push_back(vertex_edge_[i]);
            }
        if (!vertex_cell_.empty()) vertex_cell_ = std::move(kept_cells);
        if (!vertex_edge_.empty()) vertex_edge_ = std::move(kept_edges);
        for (auto& t : tris)
            for (auto& x : t) x = remap[x];
        for (auto& q : quads)
            for (auto& x : q) x = remap[x];
        mesh.points_world = std::move(points);
        mesh.triangles = std::move(tris);
        mesh.quads = std::move(quads);
        if (flags) *flags = std::move(kept_flags);
    }

    // A connected piece of the mesh all of whose vertices sit on the
    // tie-perturbed surface has a positive side made only of samples equal
    // to iso (e.g. one sample at iso among lower ones). Under the tie
    // convention iso − 0⁺ it is a real closed piece of the perturbed surface
    // {f = iso − ε}, a small sphere around those samples, and is kept; it
    // is only counted.
    std::size_t count_tie_only_components(const IndexedMesh& mesh) {
        if (std::find(suspect_.begin(), suspect_.end(), kTieVertex) ==
            suspect_.end())
            return 0;
        std::vector<std::uint32_t> parent(mesh.points_world.size());
        for (std::size_t i = 0; i < parent.size(); ++i)
            parent[i] = std::uint32_t(i);
        const auto find = [&](std::uint32_t x) {
            while (parent[x] != x) x = parent[x] = parent[parent[x]];
            return x;
        };
        const auto join = [&](std::uint32_t a, std::uint32_t b) {
            a = find(a), b = find(b);
            if (a != b) parent[std::max(a, b)] = std::min(a, b);
        };
        for (const auto& t : mesh.triangles) join(t[0], t[1]), join(t[1], t[2]);
        for (const auto& q : mesh.quads)
            join(q[0], q[1]), join(q[1], q[2]), join(q[2], q[3]);
        std::vector<std::uint8_t> has_exact(parent.size(), 0);
        for (std::size_t i = 0; i < parent.size(); ++i)
            if (suspect_[i] != kTieVertex) has_exact[find(std::uint32_t(i))] = 1;
        std::size_t count = 0;
        for (std::size_t i = 0; i < parent.size(); ++i)
            count += find(std::uint32_t(i)) == i && !has_exact[i] &&
                     suspect_[i] == kTieVertex;
        return count;
    }

    // Ties (samples equal to iso) and near-ties can leave a component whose
    // surface inside a cell has no interior point: the set {f = iso} there
    // is a corner, an edge or a face of the cell (or lies within rounding of
    // one), and every cell around it puts its vertex on that same spot.
    // Such vertices are welded into one and the faces they collapse are
    // dropped, as collapsing a zero-area patch to a point; an isolated
    // sample at iso among lower ones, the point-sized set {f = iso}, thus
    // disappears. Only vertices flagged as suspect (closer than kWeldDepth
    // to their cell's boundary, tie vertices, box crossings at a sample) are
    // compared.
    std::size_t weld_coincident(IndexedMesh& mesh, std::size_t& dropped) {
        dropped = 0;
        std::vector<std::uint32_t> cand;
        for (std::size_t i = 0; i < suspect_.size(); ++i)
            if (suspect_[i]) cand.push_back(std::uint32_t(i));
        if (cand.size() < 2) return 0;
        const auto& P = mesh.points_world;
        const auto less = [&](std::uint32_t a, std::uint32_t b) {
            const auto& p = P[a];
            const auto& q = P[b];
            if (p.x() != q.x()) return p.x() < q.x();
            if (p.y() != q.y()) return p.y() < q.y();
            if (p.z() != q.z()) return p.z() < q.z();
            return a < b;
        };
        std::sort(cand.begin(), cand.end(), less);
        // (vertex, the smallest index of its run of equal positions) for
        // every candidate but the first of its run; the full remap table is
        // built only if there is one (mostly there is none, and a fresh
        // table of every vertex costs its page faults).
        std::vector<std::pair<std::uint32_t, std::uint32_t>> merged;
        for (std::size_t a = 0; a < cand.size();) {
            std::size_t b = a + 1;
            for (; b < cand.size() && P[cand[b]] == P[cand[a]]; ++b)
                merged.emplace_back(cand[b], cand[a]);
            a = b;
        }
        if (merged.empty()) return 0;
        std::vector<std::uint32_t> rep(P.size());
        for (std::size_t i = 0; i < rep.size(); ++i) rep[i] = std::uint32_t(i);
        for (const auto& [v, r] : merged) rep[v] = r;
        const std::size_t welded = merged.size();
        std::vector<std::array<std::uint32_t, 3>> tris;
        tris.reserve(mesh.triangles.size());
        for (auto t : mesh.triangles) {
            for (auto& x : t) x = rep[x];
            if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
                ++dropped;
                continue;
            }
            tris.push_back(t);
        }
        std::vector<std::array<std::uint32_t, 4>> quads;
        for (auto q : mesh.quads) {
            std::uint32_t v[4];
            int n = 0;
            for (int i = 0; i < 4; ++i) {
                const std::uint32_t x = rep[q[std::size_t(i)]];
                if (n == 0 || v[n - 1] != x) v[n++] = x;
            }
            if (n > 1 && v[n - 1] == v[0]) --n;
            if (n == 4) quads.push_back({v[0], v[1], v[2], v[3]});
            else if (n == 3) tris.push_back({v[0], v[1], v[2]});
            else ++dropped;
        }
        compact(mesh, tris, quads, nullptr);
        return welded;
    }
    std::size_t cell_vertices_ = 0;
    std::size_t triangle_total_ = 0, quad_total_ = 0;
};

}  // namespace

namespace {

DualContourResult run_mesher(const VolumeView& volume,
                             const DualContourParams& params,
                             DualContourWorkspace::Buffers* ws) {
    const auto& d = volume.dims();
    if (d.x() < 2 || d.y() < 2 || d.z() < 2)
        throw InvalidInput("dual_contour: every dimension needs at least 2 "
                           "samples");
    if (!std::isfinite(params.isovalue))
        throw InvalidInput("dual_contour: isovalue must be finite");
    return dispatch_dtype(volume.dtype, [&](auto tag) {
        using T = decltype(tag);
        return Mesher<T>(volume, params, ws).run();
    });
}

}  // namespace

DualContourResult dual_contour(const VolumeView& volume,
                               const DualContourParams& params) {
    return run_mesher(volume, params, nullptr);
}

DualContourResult dual_contour(const VolumeView& volume,
                               const DualContourParams& params,
                               DualContourWorkspace& workspace) {
    if (!workspace.buffers_)
        workspace.buffers_ = std::make_unique<DualContourWorkspace::Buffers>();
    return run_mesher(volume, params, workspace.buffers_.get());
}

DualContourWorkspace::DualContourWorkspace() = default;
DualContourWorkspace::~DualContourWorkspace() = default;
DualContourWorkspace::DualContourWorkspace(DualContourWorkspace&&) noexcept =
    default;
DualContourWorkspace& DualContourWorkspace::operator=(
    DualContourWorkspace&&) noexcept = default;

void DualContourWorkspace::recycle(DualContourResult&& result) {
    if (!buffers_) buffers_ = std::make_unique<Buffers>();
    // A slot keeps the larger of its buffer and the result's.
    const auto keep = [](auto& slot, auto& v) {
        if (v.capacity() > slot.capacity()) move_emptied(slot, v);
    };
    keep(buffers_->points, result.mesh.points_world);
    keep(buffers_->triangles, result.mesh.triangles);
    keep(buffers_->quads, result.mesh.quads);
    keep(buffers_->vertex_cell, result.vertex_cell);
    result = DualContourResult();
}

std::size_t DualContourWorkspace::capacity_bytes() const {
    return buffers_ ? buffers_->bytes() : 0;
}

void DualContourWorkspace::release() { buffers_.reset(); }

}  // namespace isoray
