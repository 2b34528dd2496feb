#pragma once
// Region suites' comparisons: a keyed mesh in a canonical form, and random
// partitions of a cell grid into boxes.

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <vector>

#include "engine/region/mesh_region.h"

namespace isoray::test {

// A mesh as keyed faces, each rotated to start at its smallest key (the
// orientation kept), sorted; and each key's position.
struct Canonical {
    std::vector<std::vector<std::uint64_t>> faces;
    std::map<std::uint64_t, Eigen::Vector3d> position;
    bool operator==(const Canonical&) const = default;
};

Canonical canonical(const RegionMesh& r) {
    Canonical c;
    const auto add = [&](const auto& f) {
        std::vector<std::uint64_t> k;
        for (auto v : f) k.push_back(r.vertex_key[v]);
        std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
        c.faces.push_back(k);
    };
    for (const auto& f : r.mesh.triangles) add(f);
    for (const auto& f : r.mesh.quads) add(f);
    std::sort(c.faces.begin(), c.faces.end());
    for (std::size_t v = 0; v < r.vertex_key.size(); ++v)
        c.position.emplace(r.vertex_key[v], r.mesh.points_world[v]);
    return c;
}

// A mesh without keys (a stream's output, a file read back) in a canonical
// form: each face as its vertices' positions, rotated to start at the
// smallest (the orientation kept), sorted; and the sorted positions, so
// that a duplicated or unused vertex shows.
struct PositionCanonical {
    using Point = std::array<double, 3>;
    std::vector<std::vector<Point>> faces;
    std::vector<Point> points;
    bool operator==(const PositionCanonical&) const = default;
};

inline PositionCanonical canonical_by_position(const IndexedMesh& m) {
    PositionCanonical c;
    const auto point = [&](std::uint32_t v) {
        const Eigen::Vector3d& p = m.points_world[v];
        return PositionCanonical::Point{p.x(), p.y(), p.z()};
    };
    const auto add = [&](const auto& f) {
        std::vector<PositionCanonical::Point> k;
        for (auto v : f) k.push_back(point(v));
        std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
        c.faces.push_back(k);
    };
    for (const auto& f : m.triangles) add(f);
    for (const auto& f : m.quads) add(f);
    std::sort(c.faces.begin(), c.faces.end());
    for (std::uint32_t v = 0; v < m.points_world.size(); ++v) c.points.push_back(point(v));
    std::sort(c.points.begin(), c.points.end());
    return c;
}

// Boxes of a random partition of `grid`: up to `cuts` random cut planes
// per axis.
std::vector<CellBox> random_partition(const CellBox& grid, int cuts, std::mt19937& rng) {
    std::vector<std::vector<int>> planes(3);
    for (int a = 0; a < 3; ++a) {
        planes[a] = {grid.lo[a], grid.hi[a]};
        std::uniform_int_distribution<int> at(grid.lo[a] + 1, grid.hi[a] - 1);
        const int n = std::uniform_int_distribution<int>(0, cuts)(rng);
        for (int i = 0; i < n && grid.hi[a] - grid.lo[a] > 1; ++i) planes[a].push_back(at(rng));
        std::sort(planes[a].begin(), planes[a].end());
        planes[a].erase(std::unique(planes[a].begin(), planes[a].end()), planes[a].end());
    }
    std::vector<CellBox> boxes;
    for (std::size_t z = 0; z + 1 < planes[2].size(); ++z)
        for (std::size_t y = 0; y + 1 < planes[1].size(); ++y)
            for (std::size_t x = 0; x + 1 < planes[0].size(); ++x)
                boxes.push_back({{planes[0][x], planes[1][y], planes[2][z]},
                                 {planes[0][x + 1], planes[1][y + 1], planes[2][z + 1]}});
    return boxes;
}

}  // namespace isoray::test
