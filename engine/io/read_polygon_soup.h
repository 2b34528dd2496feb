#pragma once
//! \file
//! \brief Reads a mesh file as a polygon soup: points and faces exactly as
//! the file lists them, with no vertex merged, duplicated or dropped (unlike
//! a half-edge reader such as OpenMesh's, which splits off faces at
//! non-manifold edges). This is what scoring an external mesh needs: its
//! defects are measured, not repaired on the way in.
//!
//! Formats, by extension (any letter case): .ply (ASCII or binary), .obj,
//! .off and .stl, read through CGAL's polygon-soup readers. Triangles and
//! quads are kept; larger polygons are fanned into triangles from their
//! first vertex.

#include <cstddef>
#include <filesystem>

#include "engine/mesh/indexed_mesh.h"

namespace isoray {

struct PolygonSoupStats {
    std::size_t fanned_polygons = 0;  //!< polygons with more than 4 corners
    std::size_t dropped_faces = 0;    //!< faces with fewer than 3 corners
};

struct PolygonSoupResult {
    IndexedMesh mesh;
    PolygonSoupStats stats;
};

//! \throw UsageError for an extension other than .ply .obj .off .stl.
//! \throw IoError if the file is missing or cannot be parsed.
//! \throw InvalidInput if a face references a missing vertex or the mesh
//!        has 2³² or more vertices.
PolygonSoupResult read_polygon_soup(const std::filesystem::path& path);

}  // namespace isoray
