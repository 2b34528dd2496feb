#pragma once
//! \file
//! \brief Mesh files through OpenMesh IO, format chosen by extension:
//! `.ply` (binary or ASCII), `.obj` (ASCII), `.off` (binary or ASCII) and
//! `.stl` (binary or ASCII; each quad is written as two triangles, since STL
//! holds triangles only). OpenMesh's writers read the IndexedMesh directly
//! through an exporter, with no half-edge copy; the bytes are those of
//! writing `to_openmesh(mesh)` for any mesh that conversion does not split
//! (see ToOpenMeshStats). Output is written atomically (see atomic_file.h).

#include <filesystem>

#include "engine/indexed_mesh.h"
#include "engine/mesh_types.h"

namespace isoray {

enum class MeshFormat { Ply, Obj, Off, Stl };

struct WriteMeshParams {
    bool binary = true;  //!< ignored for OBJ, which is text only
};

//! \throw UsageError for an extension other than .ply .obj .off .stl
//!        (case-insensitive).
MeshFormat mesh_format_for(const std::filesystem::path& path);

//! Faces are written triangles first, then quads, each with its vertex
//! indices as stored, also where they make an edge or vertex non-manifold.
//! \throw UsageError for an unknown extension, IoError if writing fails (no
//!        file is left at `path` then).
void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path,
                const WriteMeshParams& params = {});

//! Reads any format OpenMesh can read (PLY, OBJ, OFF, STL).
//! \throw IoError if the file is missing or unreadable.
IsoMesh read_mesh(const std::filesystem::path& path);

}  // namespace isoray
