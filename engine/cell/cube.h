#pragma once
//! \file
//! \brief Corner, edge and face numbering of the unit cell, shared by every
//! per-cell table (Marching Cubes, cell topology).
//!
//! Corners follow the classic MC / paper labelling V0..V7 =
//! (000, 100, 110, 010, 001, 101, 111, 011) in (u, v, w) = (x, y, z).
//! Edge e joins kEdgeCorners[e][0] → kEdgeCorners[e][1]; edges 0–3 ring the
//! z = 0 face, 4–7 the z = 1 face, 8–11 are the z-parallel edges.

#include <array>
#include <cstdint>

namespace isoray::cube {

//! Offset (x, y, z) ∈ {0,1}³ of each corner.
inline constexpr std::array<std::array<int, 3>, 8> kCornerOffset = {{
    {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},  //
    {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1},  //
}};

inline constexpr std::array<std::array<int, 2>, 12> kEdgeCorners = {{
    {0, 1}, {1, 2}, {3, 2}, {0, 3},  // z = 0 ring (x, y, x, y edges)
    {4, 5}, {5, 6}, {7, 6}, {4, 7},  // z = 1 ring
    {0, 4}, {1, 5}, {2, 6}, {3, 7},  // z-parallel
}};

//! Axis (0 = x, 1 = y, 2 = z) each edge runs along; its first corner is the
//! low end along that axis.
inline constexpr std::array<int, 12> kEdgeAxis = {0, 1, 0, 1, 0, 1,
                                                  0, 1, 2, 2, 2, 2};

//! The corner index for an offset (x, y, z) ∈ {0,1}³.
constexpr int corner_at(int x, int y, int z) {
    for (int c = 0; c < 8; ++c)
        if (kCornerOffset[c][0] == x && kCornerOffset[c][1] == y &&
            kCornerOffset[c][2] == z)
            return c;
    return -1;
}

//! The edge joining two corners, or -1.
constexpr int edge_between(int a, int b) {
    for (int e = 0; e < 12; ++e)
        if ((kEdgeCorners[e][0] == a && kEdgeCorners[e][1] == b) ||
            (kEdgeCorners[e][0] == b && kEdgeCorners[e][1] == a))
            return e;
    return -1;
}

//! Faces: face f is perpendicular to axis f / 2, on its low (f even) or high
//! (f odd) side. kFaceCorners lists the face's corners in cyclic order.
inline constexpr std::array<std::array<int, 4>, 6> kFaceCorners = {{
    {0, 3, 7, 4},  // x = 0
    {1, 2, 6, 5},  // x = 1
    {0, 1, 5, 4},  // y = 0
    {3, 2, 6, 7},  // y = 1
    {0, 1, 2, 3},  // z = 0
    {4, 5, 6, 7},  // z = 1
}};

//! The four edges of face f, kFaceEdges[f][i] joining kFaceCorners[f][i] and
//! kFaceCorners[f][(i+1)%4].
constexpr std::array<int, 4> face_edges(int f) {
    std::array<int, 4> e{};
    for (int i = 0; i < 4; ++i)
        e[i] = edge_between(kFaceCorners[f][i], kFaceCorners[f][(i + 1) % 4]);
    return e;
}

//! face_edges(f) for every face, for hot loops: a call with a run-time f
//! searches the edge list unless the compiler folds it, and GCC stopped
//! folding it in the mesher's fill pass when the pass grew.
inline constexpr std::array<std::array<int, 4>, 6> kFaceEdges = [] {
    std::array<std::array<int, 4>, 6> t{};
    for (int f = 0; f < 6; ++f) t[std::size_t(f)] = face_edges(f);
    return t;
}();

//! Sign case of a cell: bit c is set iff corner c is positive (value ≥ iso).
using SignCase = std::uint8_t;

}  // namespace isoray::cube
