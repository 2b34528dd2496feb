#pragma once
// Internal to region meshing: what meshing a brick computes from its
// copy's samples (the brick and its halo) — the fine meshes, phase 1's in
// the copy's own frame and phase 2's in the grid's, the leaves at each
// tolerance, and the meshes at each set of its neighbours' tolerances (as
// the neighbours' leaves are their samples' too) — kept by the chunked
// mesher between level-of-detail changes, which change only tolerances.

#include <array>
#include <cstddef>
#include <optional>
#include <vector>

#include "engine/adaptive/detail/adaptive_rounds.h"
#include "engine/region/decide_brick_leaves.h"
#include "engine/region/mesh_region.h"
#include "engine/uniform/detail/fine_mesh.h"

namespace isoray::detail {

struct BrickFine {
    std::optional<FineMeshes> leaves;  // decide_brick_leaves's
    std::optional<FineMesh> faces;     // collapse_region's
    // The leaves decided at each tolerance asked so far (stats.tolerance):
    // a camera's rings take a few tolerances again and again.
    std::vector<BrickLeaves> decided;
    // The brick's meshes by the tolerances of the 27 bricks around it
    // (itself among them; −1 past the grid), whose leaves they are made of.
    using Around = std::array<double, 27>;
    std::vector<std::pair<Around, RegionMesh>> meshed;
};

// Bytes held by the meshes' arrays.
inline std::size_t held_bytes(const FineMesh& m) {
    const auto of = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    return of(m.mesh.points_world) + of(m.mesh.triangles) + of(m.mesh.quads) +
           of(m.vertex_cell) + of(m.vertex_edge);
}
inline std::size_t held_bytes(const BrickFine& f) {
    std::size_t n = 0;
    if (f.leaves) n += held_bytes(f.leaves->fine) + held_bytes(f.leaves->emb);
    if (f.faces) n += held_bytes(*f.faces);
    for (const BrickLeaves& d : f.decided) n += d.leaves.capacity() * sizeof(BrickLeaf);
    const auto of = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
    for (const auto& [around, m] : f.meshed)
        n += sizeof(around) + of(m.mesh.points_world) + of(m.mesh.triangles) +
             of(m.mesh.quads) + of(m.vertex_key);
    return n;
}

}  // namespace isoray::detail
