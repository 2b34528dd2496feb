#pragma once
// The adaptive region suites' inputs and parameters.

#include <string>
#include <vector>

#include "engine/region/decide_brick_leaves.h"
#include "engine/volume/volume.h"

namespace isoray::test {

struct Input {
    std::string name;
    Volume volume;
    double iso;
    int brick;  // cells per brick side
    bool coarsens = true;  // false: at tolerance 1 ties leave every cell finest
};

inline AdaptiveRegionParams params_for(const Input& in, double tol, bool close, bool embedded,
                                        FaceKind faces = FaceKind::Triangles) {
    AdaptiveRegionParams p;
    p.adaptive.isovalue = in.iso;
    p.adaptive.tolerance = tol;
    p.adaptive.close_boundary = close;
    p.adaptive.embedded = embedded;
    p.adaptive.faces = faces;
    p.brick = in.brick;
    return p;
}

inline std::string describe(const AdaptiveRegionParams& p) {
    return std::string(p.adaptive.close_boundary ? "closed" : "open") +
           (p.adaptive.embedded ? " embedded" : " plain") +
           (p.adaptive.faces == FaceKind::Quads ? " quads" : " triangles") + " tol " +
           std::to_string(p.adaptive.tolerance) + " brick " + std::to_string(p.brick);
}

// Every brick's coarse leaves (phase 1) over `grid`, the grid's cells.
inline std::vector<BrickLeaf> forest_of(const SampleSource& source, const CellBox& grid,
                                        const AdaptiveRegionParams& p) {
    const Eigen::Vector3i n = brick_count(grid, p.brick);
    std::vector<BrickLeaf> forest;
    for (int z = 0; z < n.z(); ++z)
        for (int y = 0; y < n.y(); ++y)
            for (int x = 0; x < n.x(); ++x) {
                const BrickLeaves b =
                    decide_brick_leaves(source, brick_cells(grid, p.brick, {x, y, z}), p);
                forest.insert(forest.end(), b.leaves.begin(), b.leaves.end());
            }
    return forest;
}

}  // namespace isoray::test
