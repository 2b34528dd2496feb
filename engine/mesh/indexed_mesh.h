#pragma once
//! \file
//! \brief The indexed polygon mesh every extractor returns.
//!
//! Orientation convention (all extractors): faces are counter-clockwise seen
//! from the negative side (value < iso), so face normals point from the
//! positive region (value ≥ iso) to the negative one. For a density volume
//! whose inside is high, normals point outward.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace isoray {

struct IndexedMesh {
    std::vector<Eigen::Vector3d> points_world;
    std::vector<std::array<std::uint32_t, 3>> triangles;
    std::vector<std::array<std::uint32_t, 4>> quads;

    std::size_t face_count() const { return triangles.size() + quads.size(); }
    bool operator==(const IndexedMesh&) const = default;
};

}  // namespace isoray
