#include "engine/adaptive/index_fine_surface.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <Eigen/Geometry>

#include "engine/cell/cell_field.h"
#include "engine/detail/huge_pages.h"
#include "engine/exceptions.h"
#include "octree/morton.h"

namespace isoray {
namespace {

using octree::CellKey;
using octree::IndexXyz;

// Fine cells handed to one task when indexing (a few dozen ns each).
constexpr std::size_t kIndexGrain = 4096;

}  // namespace

OctreeGridSampler::OctreeGridSampler(const VolumeView& v, int lo_)
    : view(v), lo(lo_) {
    const auto& d = v.dims();
    padded_ = {.view = v, .nx = d.x(), .ny = d.y(), .nz = d.z(), .padded = true,
               .outside = lo_ < 0 ? value_range(v).min : 0.0};
}

double OctreeGridSampler::operator()(long x, long y, long z) const {
    return padded_(x + lo, y + lo, z + lo);
}

Eigen::Vector3d OctreeGridSampler::to_index(const Eigen::Vector3d& world) const {
    const auto& g = view.geometry;
    return (world - g.origin_world).cwiseQuotient(g.spacing_world) -
           Eigen::Vector3d::Constant(double(lo));
}

Eigen::Vector3d OctreeGridSampler::to_world(const Eigen::Vector3d& index) const {
    return view.to_world(index + Eigen::Vector3d::Constant(double(lo)));
}

void FineSurface::index_codes() {
    const int depth = box.depth;
    prefix_level = 0;
    while (prefix_level < depth &&
           (std::size_t{1} << (3 * (prefix_level + 1))) <= 8 * cells.size())
        ++prefix_level;
    const int shift = 3 * (depth - prefix_level);
    const std::size_t buckets = std::size_t{1} << (3 * prefix_level);
    prefix_start.assign(buckets + 1, 0);
    // Count per bucket, then an exclusive scan: bucket p starts after all
    // cells of smaller prefixes.
    for (const FineCell& c : cells) ++prefix_start[(c.code >> shift) + 1];
    for (std::size_t p = 0; p < buckets; ++p)
        prefix_start[p + 1] += prefix_start[p];
}

std::size_t FineSurface::lower_bound(std::uint64_t code) const {
    std::size_t first = 0, last = cells.size();
    if (!prefix_start.empty()) {
        const int shift = 3 * (box.depth - prefix_level);
        const std::uint64_t p = code >> shift;
        if (p + 1 >= prefix_start.size()) return cells.size();
        first = prefix_start[p];
        // A code on a bucket boundary: every earlier cell is smaller.
        if ((code & ((std::uint64_t{1} << shift) - 1)) == 0) return first;
        last = prefix_start[p + 1];
    }
    return lower_bound_in(first, last, code);
}

std::size_t FineSurface::lower_bound_in(std::size_t first, std::size_t last,
                                        std::uint64_t code) const {
    // A few cells (a fine neighbour in is_flat): a scan beats bisection.
    if (last - first <= 8) {
        while (first < last && cells[first].code < code) ++first;
        return first;
    }
    const auto by_code = [](const FineCell& c, std::uint64_t x) {
        return c.code < x;
    };
    return std::size_t(std::lower_bound(cells.begin() + std::ptrdiff_t(first),
                                        cells.begin() + std::ptrdiff_t(last),
                                        code, by_code) -
                       cells.begin());
}

std::pair<std::size_t, std::size_t> FineSurface::cells_in(
    const CellKey& key) const {
    const std::uint64_t c0 = octree::finest_code(key, box.depth);
    return cells_in_codes(c0, c0 + octree::finest_cell_count(key, box.depth));
}

FineSurface index_fine_surface(const VolumeView& volume,
                               const detail::FineMesh& fine, double isovalue,
                               bool close_boundary) {
    const IndexedMesh& mesh = fine.mesh;
    const std::size_t nv = mesh.points_world.size();
    if (fine.vertex_cell.size() != nv)
        throw InvalidInput("index_fine_surface: the fine mesh has no vertex "
                           "cells (detail::dual_contour_with_cells)");
    FineSurface s;
    s.lo = close_boundary ? -1 : 0;
    const long extra = close_boundary ? 1 : -1;
    const IndexXyz n{std::uint32_t(volume.dims().x() + extra),
                     std::uint32_t(volume.dims().y() + extra),
                     std::uint32_t(volume.dims().z() + extra)};
    s.box = octree::make_root_box(n);

    // Cells in vertex order (each cell's vertices are consecutive), then
    // sorted by Morton code. The large arrays here are advised for huge
    // pages (see huge_pages.h); at most one cell per vertex.
    detail::reserve_on_huge_pages(s.cells, nv);
    for (std::size_t v = 0; v < nv;) {
        const std::int64_t id = fine.vertex_cell[v];
        std::size_t w = v + 1;
        while (w < nv && fine.vertex_cell[w] == id) ++w;
        if (id != detail::kNoCell) {
            FineCell c;
            c.x = std::uint32_t(id % n[0]);
            c.y = std::uint32_t((id / n[0]) % n[1]);
            c.z = std::uint32_t(id / (std::int64_t(n[0]) * n[1]));
            c.code = octree::morton_encode(c.x, c.y, c.z);
            c.first_vertex = std::uint32_t(v);
            c.vertex_count = std::uint32_t(w - v);
            s.cells.push_back(c);
        }
        v = w;
    }
    // Codes are distinct (one cell per run of vertices), so the parallel
    // sort's order is the one order.
    parallel_sort(ExecutionPolicy::Parallel, s.cells.begin(), s.cells.end(),
                  [](const FineCell& a, const FineCell& b) { return a.code < b.code; });
    s.index_codes();
    detail::assign_on_huge_pages(s.vertex_cell, nv, kNoFineCell);
    for (std::size_t c = 0; c < s.cells.size(); ++c)
        for (std::uint32_t k = 0; k < s.cells[c].vertex_count; ++k)
            s.vertex_cell[s.cells[c].first_vertex + k] = std::uint32_t(c);

    // Vertex → faces, counted then filled (face order within a vertex is
    // face order).
    const std::size_t nt = mesh.triangles.size();
    detail::assign_on_huge_pages(s.face_offset, nv + 1, 0u);
    for (const auto& t : mesh.triangles)
        for (auto x : t) ++s.face_offset[x + 1];
    for (const auto& q : mesh.quads)
        for (auto x : q) ++s.face_offset[x + 1];
    for (std::size_t v = 0; v < nv; ++v) s.face_offset[v + 1] += s.face_offset[v];
    detail::assign_on_huge_pages(s.faces, s.face_offset[nv], 0u);
    std::vector<std::uint32_t> cursor;
    detail::reserve_on_huge_pages(cursor, nv);
    cursor.assign(s.face_offset.begin(), s.face_offset.end() - 1);
    for (std::size_t f = 0; f < nt; ++f)
        for (auto x : mesh.triangles[f]) s.faces[cursor[x]++] = std::uint32_t(f);
    for (std::size_t f = 0; f < mesh.quads.size(); ++f)
        for (auto x : mesh.quads[f]) s.faces[cursor[x]++] = std::uint32_t(nt + f);

    // Rule 1: one vertex, only plain quads of four cells, no tie sample.
    const OctreeGridSampler sample(volume, s.lo);
    parallel_for(ExecutionPolicy::Parallel, s.cells.size(), kIndexGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            FineCell& cell = s.cells[c];
            bool ok = cell.vertex_count == 1;
            for (int q = 0; q < 8 && ok; ++q)
                ok = sample(cell.x + (q & 1), cell.y + (q >> 1 & 1),
                            cell.z + (q >> 2 & 1)) != isovalue;
            const std::uint32_t v = cell.first_vertex;
            for (std::uint32_t i = s.face_offset[v];
                 ok && i < s.face_offset[v + 1]; ++i) {
                const std::uint32_t f = s.faces[i];
                if (f < nt) {
                    ok = false;
                    break;
                }
                const auto& quad = mesh.quads[f - nt];
                for (int a = 0; a < 4 && ok; ++a) {
                    const std::uint32_t ca = s.vertex_cell[quad[std::size_t(a)]];
                    ok = ca != kNoFineCell;
                    for (int b2 = 0; b2 < a && ok; ++b2)
                        ok = ca != s.vertex_cell[quad[std::size_t(b2)]];
                }
            }
            cell.is_simple = ok;
        }
    });
    detail::assign_on_huge_pages(s.complex_prefix, s.cells.size() + 1, 0u);
    for (std::size_t c = 0; c < s.cells.size(); ++c)
        s.complex_prefix[c + 1] = s.complex_prefix[c] + !s.cells[c].is_simple;

    // Geometry in index space, once, for the flatness rule.
    std::vector<Eigen::Vector3d> vertex_index;
    detail::resize_on_huge_pages(vertex_index, nv);
    parallel_for(ExecutionPolicy::Parallel, nv, kIndexGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t v = b; v < e; ++v)
            vertex_index[v] = sample.to_index(mesh.points_world[v]);
    });
    detail::resize_on_huge_pages(s.face_area, nt + mesh.quads.size());
    parallel_for(ExecutionPolicy::Parallel, s.face_area.size(), kIndexGrain,
                 [&](std::size_t b, std::size_t e) {
        const auto& P = vertex_index;
        for (std::size_t f = b; f < e; ++f) {
            if (f < nt) {
                const auto& t = mesh.triangles[f];
                s.face_area[f] = (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]);
            } else {
                const auto& q = mesh.quads[f - nt];
                s.face_area[f] = (P[q[2]] - P[q[0]]).cross(P[q[3]] - P[q[1]]);
            }
        }
    });
    // Edge crossings, then the cell's vertices: count → scan → fill. The
    // crossings are found twice (three samples each) rather than held
    // between the passes (72 bytes per cell).
    const auto for_each_crossing = [&](const FineCell& cell, auto&& f) {
        const long x = cell.x, y = cell.y, z = cell.z;
        const double t0 = sample(x, y, z) - isovalue;
        for (int a = 0; a < 3; ++a) {
            const double t1 =
                sample(x + (a == 0), y + (a == 1), z + (a == 2)) - isovalue;
            if ((t0 >= 0) == (t1 >= 0)) continue;
            Eigen::Vector3d p{double(x), double(y), double(z)};
            p[a] += edge_root(t0, t1);
            f(p);
        }
    };
    detail::assign_on_huge_pages(s.point_offset, s.cells.size() + 1, 0u);
    parallel_for(ExecutionPolicy::Parallel, s.cells.size(), kIndexGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            std::uint32_t n = s.cells[c].vertex_count;
            for_each_crossing(s.cells[c], [&](const Eigen::Vector3d&) { ++n; });
            s.point_offset[c + 1] = n;
        }
    });
    for (std::size_t c = 0; c < s.cells.size(); ++c)
        s.point_offset[c + 1] += s.point_offset[c];
    detail::resize_on_huge_pages(s.points, s.point_offset.back());
    parallel_for(ExecutionPolicy::Parallel, s.cells.size(), kIndexGrain,
                 [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
            Eigen::Vector3d* out = s.points.data() + s.point_offset[c];
            const FineCell& cell = s.cells[c];
            for_each_crossing(cell, [&](const Eigen::Vector3d& p) { *out++ = p; });
            for (std::uint32_t k = 0; k < cell.vertex_count; ++k)
                *out++ = vertex_index[cell.first_vertex + k];
        }
    });
    return s;
}

}  // namespace isoray
