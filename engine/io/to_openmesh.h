#pragma once
//! \file
//! \brief Stage: IndexedMesh → OpenMesh `IsoMesh`, keeping vertex and face
//! order (vertex i of the input is vertex handle i of the output).

#include <cstddef>

#include "engine/mesh/indexed_mesh.h"
#include "engine/io/mesh_types.h"

namespace isoray {

struct ToOpenMeshStats {
    //! Faces a half-edge structure cannot hold as given (they would create a
    //! non-manifold edge or vertex); each was added on its own copies of its
    //! vertices, as OpenMesh's own readers do, so no face is lost.
    std::size_t faces_split_off = 0;
};

struct ToOpenMeshResult {
    IsoMesh mesh;
    ToOpenMeshStats stats;
};

//! Triangles first, then quads, each in input order.
ToOpenMeshResult to_openmesh(const IndexedMesh& mesh);

//! The inverse: points and faces (3- or 4-gons; larger polygons are fanned
//! into triangles) of an OpenMesh mesh.
IndexedMesh from_openmesh(const IsoMesh& mesh);

}  // namespace isoray
