#pragma once
// The surface topology implied by the per-cell classification alone, with no
// mesh: a check that the mesher glues exactly what classify_cell describes.
// (classify_cell itself is checked against a lattice oracle in its own
// suite; tests/support/trilinear_topology.h is the independent global
// reference.)
//
// Euler characteristic by additivity of the compactly supported χ over the
// open strata of the grid: a component with b loops inside an open cell is a
// sphere with b holes (χ_c = 2 − b), a contour segment inside an open face an
// open arc (χ_c = −1), a crossing inside an open edge a point (+1):
//   χ(S) = Σ_cells Σ_components (2 − b) − Σ_faces segments + Σ_edges crossings.
// Components: union-find over (cell, component), joined across every face
// segment shared by two cells.
//
// Ties follow the classifier's convention (a sample equal to iso is
// positive, iso − 0⁺): a component whose positive side holds only samples
// at iso (one sample at iso among lower ones) is a small closed surface
// around them, and is counted like any other.

#include <map>
#include <numeric>
#include <vector>

#include "engine/cell/classify_cell.h"
#include "engine/volume/volume.h"

namespace isoray::test {

struct CellGraphTopology {
    long euler = 0;
    long components = 0;
};

inline CellGraphTopology cell_graph_topology(const VolumeView& v, double iso) {
    const int nx = v.dims().x(), ny = v.dims().y(), nz = v.dims().z();
    const int cx = nx - 1, cy = ny - 1, cz = nz - 1;
    std::vector<CellTopology> cells(std::size_t(cx) * cy * cz);
    auto id = [&](int i, int j, int k) {
        return (std::size_t(k) * cy + j) * cx + i;
    };
    for (int k = 0; k < cz; ++k)
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) {
                CellCorners c;
                for (int q = 0; q < 8; ++q) {
                    const auto& o = cube::kCornerOffset[std::size_t(q)];
                    c.value[std::size_t(q)] = v.value(i + o[0], j + o[1], k + o[2]);
                }
                c.isovalue = iso;
                cells[id(i, j, k)] = classify_cell(c);
            }
    CellGraphTopology out;
    // Node numbering: (cell, component) → running index.
    std::vector<std::size_t> first(cells.size() + 1, 0);
    for (std::size_t q = 0; q < cells.size(); ++q)
        first[q + 1] = first[q] + cells[q].component_count;
    std::vector<std::size_t> parent(first.back());
    std::vector<long> node_euler(first.back(), 0);
    std::iota(parent.begin(), parent.end(), std::size_t{0});
    auto find = [&](std::size_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (int k = 0; k < cz; ++k)
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i) {
                const CellTopology& t = cells[id(i, j, k)];
                const std::size_t base = first[id(i, j, k)];
                for (int c = 0; c < t.component_count; ++c) {
                    node_euler[base + std::size_t(c)] +=
                        2 - t.components[std::size_t(c)].loop_count;
                }
                for (int l = 0; l < t.loop_count; ++l) {
                    const CellLoop& loop = t.loops[std::size_t(l)];
                    for (int s = 0; s < loop.edge_count; ++s) {
                        const int f = loop.faces[std::size_t(s)];
                        const int axis = f / 2;
                        int n[3] = {i, j, k};
                        n[axis] += (f % 2) ? 1 : -1;
                        const bool inside = n[axis] >= 0 &&
                                            n[axis] < (axis == 0 ? cx : axis == 1 ? cy : cz);
                        // Interior faces are counted from their lower cell.
                        if (inside && f % 2 == 0) continue;
                        node_euler[base + std::size_t(t.edge_component[std::size_t(
                            loop.edges[std::size_t(s)])])] -= 1;
                        if (!inside) continue;
                        // The same grid edge in the neighbour: its corners
                        // with the face axis flipped.
                        const int e = loop.edges[std::size_t(s)];
                        int moved[2];
                        for (int z = 0; z < 2; ++z) {
                            auto o = cube::kCornerOffset[std::size_t(
                                cube::kEdgeCorners[std::size_t(e)][std::size_t(z)])];
                            o[std::size_t(axis)] = 1 - o[std::size_t(axis)];
                            moved[z] = cube::corner_at(o[0], o[1], o[2]);
                        }
                        const int e_n = cube::edge_between(moved[0], moved[1]);
                        const std::size_t qn = id(n[0], n[1], n[2]);
                        const int cn = cells[qn].edge_component[std::size_t(e_n)];
                        const int cc = t.edge_component[std::size_t(e)];
                        parent[find(first[id(i, j, k)] + std::size_t(cc))] =
                            find(first[qn] + std::size_t(cn));
                    }
                }
            }
    // Each cut grid edge, credited to the component crossing it in one cell
    // that contains it (the cell whose corner V0..V7 it starts from).
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const bool p = v.value(i, j, k) >= iso;
                for (int a = 0; a < 3; ++a) {
                    const int d[3] = {a == 0, a == 1, a == 2};
                    const int q[3] = {i + d[0], j + d[1], k + d[2]};
                    if (q[0] >= nx || q[1] >= ny || q[2] >= nz) continue;
                    if ((v.value(q[0], q[1], q[2]) >= iso) == p) continue;
                    // A cell containing the edge: shift back where needed.
                    const int c[3] = {std::min(i, cx - 1), std::min(j, cy - 1),
                                std::min(k, cz - 1)};
                    const int lo[3] = {i - c[0], j - c[1], k - c[2]};
                    const int corner0 = cube::corner_at(lo[0], lo[1], lo[2]);
                    const int corner1 = cube::corner_at(lo[0] + d[0], lo[1] + d[1],
                                                        lo[2] + d[2]);
                    const int e = cube::edge_between(corner0, corner1);
                    const std::size_t cell = id(c[0], c[1], c[2]);
                    node_euler[first[cell] + std::size_t(
                                   cells[cell].edge_component[std::size_t(e)])] += 1;
                }
            }
    std::vector<long> set_euler(parent.size(), 0);
    for (std::size_t x = 0; x < parent.size(); ++x)
        set_euler[find(x)] += node_euler[x];
    for (std::size_t x = 0; x < parent.size(); ++x) {
        if (find(x) != x) continue;
        out.euler += set_euler[x];
        ++out.components;
    }
    return out;
}
}  // namespace isoray::test
