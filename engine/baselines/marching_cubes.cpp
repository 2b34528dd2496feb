#include "engine/baselines/marching_cubes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "engine/baselines/marching_cubes_table.h"
#include "engine/detail/huge_pages.h"
#include "engine/detail/tie_depth.h"
#include "engine/cell/cube.h"

namespace isoray {
namespace {

// Samples per task (the row grain is this over the row length): a task's
// work then dwarfs TBB's scheduling cost per task (docs/performance.md,
// "Small costs behind code choices"), and a 128³ volume still splits into
// 128 tasks for load balance.
constexpr std::size_t kSamplesPerTask = std::size_t{1} << 14;

// The 4 grid rows a cell row (j, k) touches, as a 2-bit "column" index
// dj + 2·dk: row (j + dj, k + dk). The sign column of sample index i holds
// bit dj + 2·dk iff sample (i, j + dj, k + dk) is positive.
constexpr int row_slot(int dj, int dk) { return dj + 2 * dk; }

// Case bits contributed by the sign column at i (low) and at i + 1 (high),
// so that case = kColumnCase.low[col(i)] | kColumnCase.high[col(i + 1)].
struct ColumnCase {
    std::array<std::uint8_t, 16> low{};
    std::array<std::uint8_t, 16> high{};
};

constexpr ColumnCase make_column_case() {
    ColumnCase cc;
    for (int col = 0; col < 16; ++col) {
        for (int c = 0; c < 8; ++c) {
            const auto& o = cube::kCornerOffset[c];
            if (((col >> row_slot(o[1], o[2])) & 1) == 0) continue;
            auto& half = (o[0] == 0) ? cc.low : cc.high;
            half[col] = std::uint8_t(half[col] | (1u << c));
        }
    }
    return cc;
}

inline constexpr ColumnCase kColumnCase = make_column_case();

// Where the vertex of cell edge e lives. The edge is owned by the sample at
// the low end of its axis, offset (di, dj, dk) from the cell's corner 0: in
// row slot row_slot(dj, dk), axis `axis`. Within a row the owned cut edges of
// one axis are ranked by i, so the cell sweep keeps one running rank per
// (row, axis) and advances it by the edges the cell owns at di = 0; an edge
// at di = 1 (only y or z edges) is the next edge of its (row, axis) after its
// `low_edge` partner at di = 0.
struct EdgeSlot {
    int row = 0;
    int axis = 0;
    int di = 0;
    int low_edge = -1;  // the edge with the same (row, axis) at di = 0
};

constexpr std::array<EdgeSlot, 12> make_edge_slots() {
    std::array<EdgeSlot, 12> s{};
    for (int e = 0; e < 12; ++e) {
        const auto& o = cube::kCornerOffset[cube::kEdgeCorners[e][0]];
        s[e] = {row_slot(o[1], o[2]), cube::kEdgeAxis[e], o[0], -1};
    }
    for (int e = 0; e < 12; ++e)
        for (int f = 0; f < 12; ++f)
            if (s[f].di == 0 && s[f].row == s[e].row && s[f].axis == s[e].axis)
                s[e].low_edge = f;
    return s;
}

inline constexpr std::array<EdgeSlot, 12> kEdgeSlots = make_edge_slots();

// A di = 0 edge is its own partner; a di = 1 edge has a di = 0 partner.
constexpr bool every_edge_has_low_partner() {
    for (int e = 0; e < 12; ++e) {
        const int low = kEdgeSlots[e].low_edge;
        if (low < 0 || kEdgeSlots[low].di != 0 ||
            (kEdgeSlots[e].di == 0) != (low == e))
            return false;
    }
    return true;
}
static_assert(every_edge_has_low_partner(),
              "each (row, axis) of a cell edge must have an edge at di = 0");

// Per grid row counts from pass 1. The offset arrays hold counts, then the
// scan turns them into offsets; their extra last entry becomes the total, so
// row r's range is [offset[r], offset[r + 1]).
struct RowCounts {
    explicit RowCounts(std::size_t rows)
        : x_edges(rows),
          y_edges(rows),
          vertex_offset(rows + 1),
          triangle_offset(rows + 1),
          active_cells(rows) {}

    std::vector<std::size_t> x_edges;          // cut x-edges owned by the row
    std::vector<std::size_t> y_edges;          // cut y-edges owned by the row
    std::vector<std::size_t> vertex_offset;    // all cut owned edges
    std::vector<std::size_t> triangle_offset;  // cell row (j, k)
    std::vector<std::size_t> active_cells;     // cell row (j, k)
};

template <class T>
class Extractor {
public:
    Extractor(const VolumeView& volume, const MarchingCubesParams& params)
        : volume_(volume),
          samples_(volume.samples<T>().data()),
          iso_(params.isovalue),
          nx_(std::size_t(volume.dims().x())),
          ny_(std::size_t(volume.dims().y())),
          nz_(std::size_t(volume.dims().z())),
          policy_(params.policy),
          table_(marching_cubes_table()),
          tie_fraction_(detail::float32_tie_depth(
              volume, Eigen::Vector3d::Zero(),
              (volume.dims() - Eigen::Vector3i::Ones()).cast<double>())) {}

    MarchingCubesResult run() {
        MarchingCubesResult result;
        const std::size_t rows = ny_ * nz_;
        const std::size_t grain =
            std::max<std::size_t>(1, kSamplesPerTask / nx_);
        RowCounts counts(rows);

        // 1. Count cut owned edges and triangles per grid row.
        parallel_for(policy_, rows, grain, [&](std::size_t b, std::size_t e) {
            for (std::size_t r = b; r < e; ++r) count_row(r, counts);
        });

        // 2. Scan the counts into offsets (serial: one entry per row, far
        //    below 1 % of the sweep).
        const std::size_t n_vertices =
            exclusive_scan(std::span<std::size_t>(counts.vertex_offset));
        const std::size_t n_triangles =
            exclusive_scan(std::span<std::size_t>(counts.triangle_offset));
        if (n_vertices > std::numeric_limits<std::uint32_t>::max())
            throw InvalidInput(
                "marching cubes: more than 2^32 - 1 vertices, too many for "
                "32-bit indices");
        for (std::size_t a : counts.active_cells)
            result.stats.active_cells += a;
        result.stats.vertices = n_vertices;
        result.stats.triangles = n_triangles;

        // 3. Fill each row's disjoint ranges.
        detail::resize_on_huge_pages(result.mesh.points_world, n_vertices);
        detail::resize_on_huge_pages(result.mesh.triangles, n_triangles);
        parallel_for(policy_, rows, grain, [&](std::size_t b, std::size_t e) {
            for (std::size_t r = b; r < e; ++r) {
                fill_vertices(r, counts, result.mesh.points_world);
                fill_triangles(r, counts, result.mesh.triangles);
            }
        });
        return result;
    }

private:
    bool positive(const T& v) const { return double(v) >= iso_; }
    bool cut(const T& a, const T& b) const {
        return positive(a) != positive(b);
    }
    // Vertex parameter from a towards b; b ≠ a whenever the edge is cut. A
    // sample equal to iso is positive (iso − 0⁺): the crossing of the
    // perturbed field lies just off it, kept tie_fraction_ away so that the
    // crossings on the edges around that sample stay apart, in double and
    // after float32 rounding, instead of all landing on the sample.
    double crossing(const T& a, const T& b) const {
        const double t = (iso_ - double(a)) / (double(b) - double(a));
        return std::clamp(t, tie_fraction_, 1.0 - tie_fraction_);
    }

    const T* row_samples(std::size_t j, std::size_t k) const {
        return samples_ + (k * ny_ + j) * nx_;
    }
    bool has_cells(std::size_t j, std::size_t k) const {
        return j + 1 < ny_ && k + 1 < nz_;
    }

    // Sign column at sample index i of the 4 rows around cell row (j, k).
    unsigned column(const std::array<const T*, 4>& rows, std::size_t i) const {
        return unsigned(positive(rows[0][i])) |
               unsigned(positive(rows[1][i])) << 1 |
               unsigned(positive(rows[2][i])) << 2 |
               unsigned(positive(rows[3][i])) << 3;
    }

    std::array<const T*, 4> cell_rows(std::size_t j, std::size_t k) const {
        std::array<const T*, 4> rows{};
        for (int dk = 0; dk < 2; ++dk)
            for (int dj = 0; dj < 2; ++dj)
                rows[row_slot(dj, dk)] = row_samples(j + dj, k + dk);
        return rows;
    }

    void count_row(std::size_t r, RowCounts& counts) const {
        const std::size_t j = r % ny_, k = r / ny_;
        std::size_t nx_cut = 0, ny_cut = 0, nz_cut = 0;
        std::size_t triangles = 0, active = 0;
        if (has_cells(j, k)) {
            // One sweep over the sign columns gives the cells and the row's
            // own edges: bit 0 of a column is sample (i, j, k), bit 1 its
            // y-neighbour, bit 2 its z-neighbour.
            const auto rows = cell_rows(j, k);
            unsigned col = column(rows, 0);
            for (std::size_t i = 0; i + 1 < nx_; ++i) {
                const unsigned next = column(rows, i + 1);
                nx_cut += (col ^ next) & 1u;
                ny_cut += (col ^ (col >> 1)) & 1u;
                nz_cut += (col ^ (col >> 2)) & 1u;
                const McCase& mc =
                    table_[kColumnCase.low[col] | kColumnCase.high[next]];
                triangles += mc.n_triangles;
                active += (mc.cut_edges != 0);
                col = next;
            }
            ny_cut += (col ^ (col >> 1)) & 1u;
            nz_cut += (col ^ (col >> 2)) & 1u;
        } else {
            // Last row along y or z: no cells, but it still owns the edges
            // that continue along the other axes.
            const T* p = row_samples(j, k);
            for (std::size_t i = 0; i + 1 < nx_; ++i)
                nx_cut += cut(p[i], p[i + 1]);
            if (j + 1 < ny_) {
                const T* q = row_samples(j + 1, k);
                for (std::size_t i = 0; i < nx_; ++i) ny_cut += cut(p[i], q[i]);
            }
            if (k + 1 < nz_) {
                const T* q = row_samples(j, k + 1);
                for (std::size_t i = 0; i < nx_; ++i) nz_cut += cut(p[i], q[i]);
            }
        }
        counts.x_edges[r] = nx_cut;
        counts.y_edges[r] = ny_cut;
        counts.vertex_offset[r] = nx_cut + ny_cut + nz_cut;
        counts.triangle_offset[r] = triangles;
        counts.active_cells[r] = active;
    }

    Eigen::Vector3d to_world(double i, double j, double k) const {
        return volume_.to_world(Eigen::Vector3d(i, j, k));
    }

    void fill_vertices(std::size_t r, const RowCounts& counts,
                       std::vector<Eigen::Vector3d>& points) const {
        const std::size_t j = r % ny_, k = r / ny_;
        const double dj = double(j), dk = double(k);
        const T* p = row_samples(j, k);
        std::size_t w = counts.vertex_offset[r];
        if (w == counts.vertex_offset[r + 1]) return;
        for (std::size_t i = 0; i + 1 < nx_; ++i)
            if (cut(p[i], p[i + 1]))
                points[w++] =
                    to_world(double(i) + crossing(p[i], p[i + 1]), dj, dk);
        if (j + 1 < ny_) {
            const T* q = row_samples(j + 1, k);
            for (std::size_t i = 0; i < nx_; ++i)
                if (cut(p[i], q[i]))
                    points[w++] =
                        to_world(double(i), dj + crossing(p[i], q[i]), dk);
        }
        if (k + 1 < nz_) {
            const T* q = row_samples(j, k + 1);
            for (std::size_t i = 0; i < nx_; ++i)
                if (cut(p[i], q[i]))
                    points[w++] =
                        to_world(double(i), dj, dk + crossing(p[i], q[i]));
        }
    }

    // First vertex id of the cut edges of `axis` owned by row (j, k).
    std::size_t axis_base(std::size_t j, std::size_t k, int axis,
                          const RowCounts& counts) const {
        const std::size_t r = k * ny_ + j;
        std::size_t base = counts.vertex_offset[r];
        if (axis >= 1) base += counts.x_edges[r];
        if (axis >= 2) base += counts.y_edges[r];
        return base;
    }

    void fill_triangles(std::size_t r, const RowCounts& counts,
                        std::vector<std::array<std::uint32_t, 3>>& out) const {
        const std::size_t j = r % ny_, k = r / ny_;
        std::size_t w = counts.triangle_offset[r];
        if (!has_cells(j, k) || w == counts.triangle_offset[r + 1]) return;
        // Vertex id of cell edge e at sweep position i:
        // base[e] + rank[low_edge] (+ 1 if the di = 0 partner is cut, for
        // di = 1), rank counting the cut edges of that (row, axis) before i.
        std::array<std::size_t, 12> base{};
        for (int e = 0; e < 12; ++e) {
            const EdgeSlot& s = kEdgeSlots[e];
            base[e] = axis_base(j + std::size_t(s.row & 1),
                                k + std::size_t(s.row >> 1), s.axis, counts);
        }
        std::array<std::size_t, 12> rank{};
        std::array<std::uint32_t, 12> id{};
        const auto rows = cell_rows(j, k);
        unsigned col = column(rows, 0);
        for (std::size_t i = 0; i + 1 < nx_; ++i) {
            const unsigned next = column(rows, i + 1);
            const McCase& mc =
                table_[kColumnCase.low[col] | kColumnCase.high[next]];
            const unsigned cut_edges = mc.cut_edges;
            col = next;
            if (cut_edges == 0) continue;  // no vertex, no rank changes
            for (int e = 0; e < 12; ++e) {
                if (((cut_edges >> e) & 1u) == 0) continue;
                const EdgeSlot& s = kEdgeSlots[e];
                std::size_t v = base[e] + rank[s.low_edge];
                if (s.di == 1) v += (cut_edges >> s.low_edge) & 1u;
                id[e] = std::uint32_t(v);
            }
            for (int t = 0; t < mc.n_triangles; ++t) {
                const auto& tri = mc.triangles[t];
                out[w++] = {id[tri[0]], id[tri[1]], id[tri[2]]};
            }
            for (int e = 0; e < 12; ++e)
                if (kEdgeSlots[e].di == 0) rank[e] += (cut_edges >> e) & 1u;
        }
    }

    VolumeView volume_;
    const T* samples_;
    double iso_;
    std::size_t nx_, ny_, nz_;
    ExecutionPolicy policy_;
    const std::array<McCase, 256>& table_;
    const double tie_fraction_;  // of an edge (see crossing())
};

}  // namespace

MarchingCubesResult marching_cubes(const VolumeView& volume,
                                   const MarchingCubesParams& params) {
    checked_sample_count(volume.geometry);
    if (volume.data == nullptr)
        throw InvalidInput("marching cubes: volume has no sample data");
    if (!std::isfinite(params.isovalue))
        throw InvalidInput("marching cubes: isovalue must be finite");
    const Eigen::Vector3i& d = volume.dims();
    if (d.x() < 2 || d.y() < 2 || d.z() < 2) return {};
    return dispatch_dtype(volume.dtype, [&](auto tag) {
        return Extractor<decltype(tag)>(volume, params).run();
    });
}

}  // namespace isoray
