#pragma once
// Crossing faces of a mesh: score_quality's exact (CGAL) search for
// intersecting face pairs, with every quad split along the diagonal a–c
// and again along b–d (a consumer may split a quad either way, so both
// must be embedded), on the coordinates a float32 file holds.

#include <algorithm>
#include <cstddef>

#include "engine/detail/tie_depth.h"
#include "engine/mesh/indexed_mesh.h"
#include "engine/quality/score_quality.h"

namespace isoray::test {

//! `m` with every quad split along a–c (or b–d).
inline IndexedMesh split_all(const IndexedMesh& m, bool along_ac) {
    IndexedMesh out = m;
    out.quads.clear();
    for (const auto& q : m.quads) {
        if (along_ac) {
            out.triangles.push_back({q[0], q[1], q[2]});
            out.triangles.push_back({q[0], q[2], q[3]});
        } else {
            out.triangles.push_back({q[1], q[2], q[3]});
            out.triangles.push_back({q[1], q[3], q[0]});
        }
    }
    return out;
}

//! `m` with its coordinates rounded to float32, as such a file holds them.
inline IndexedMesh rounded_to_float32(IndexedMesh m) {
    for (auto& p : m.points_world) p = detail::rounded_to_float32(p);
    return m;
}

//! Intersecting face pairs of `m` as it is: the larger count of its two
//! quad splits (the triangles alone when it has no quads).
inline std::size_t crossing_pairs(const IndexedMesh& m) {
    const auto pairs = [](const IndexedMesh& t) {
        return score_quality(t, {}).self_intersections.intersecting_face_pairs;
    };
    if (m.quads.empty()) return pairs(m);
    return std::max(pairs(split_all(m, true)), pairs(split_all(m, false)));
}

}  // namespace isoray::test
