#pragma once
//! \file
//! \brief Mesh files through OpenMesh IO, format chosen by extension:
//! `.ply` (binary or ASCII), `.obj` (ASCII), `.off` (binary or ASCII) and
//! `.stl` (binary or ASCII; quads are split into triangles first, since STL
//! holds triangles only). Output is written atomically (see atomic_file.h).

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

//! \throw UsageError for an unknown extension, IoError if writing fails (no
//!        file is left at `path` then).
void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path,
                const WriteMeshParams& params = {});

//! Reads any format OpenMesh can read (PLY, OBJ, OFF, STL).
//! \throw IoError if the file is missing or unreadable.
IsoMesh read_mesh(const std::filesystem::path& path);

}  // namespace isoray
