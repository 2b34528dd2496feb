#include "engine/write_mesh.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <algorithm>
#include <cctype>
#include <string>

#include "engine/atomic_file.h"
#include "engine/exceptions.h"
#include "engine/to_openmesh.h"

namespace isoray {

MeshFormat mesh_format_for(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::ranges::transform(ext, ext.begin(), [](unsigned char c) {
        return char(std::tolower(c));
    });
    if (ext == ".ply") return MeshFormat::Ply;
    if (ext == ".obj") return MeshFormat::Obj;
    if (ext == ".off") return MeshFormat::Off;
    if (ext == ".stl") return MeshFormat::Stl;
    throw UsageError("unknown output extension '" + path.extension().string() +
                     "' in '" + path.string() +
                     "' (expected .ply, .obj, .off or .stl)");
}

void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path,
                const WriteMeshParams& params) {
    const MeshFormat format = mesh_format_for(path);
    IndexedMesh split;
    const IndexedMesh* source = &mesh;
    if (format == MeshFormat::Stl && !mesh.quads.empty()) {
        split.points_world = mesh.points_world;
        split.triangles = mesh.triangles;
        for (const auto& q : mesh.quads) {
            split.triangles.push_back({q[0], q[1], q[2]});
            split.triangles.push_back({q[0], q[2], q[3]});
        }
        source = &split;
    }
    const IsoMesh om = to_openmesh(*source).mesh;
    OpenMesh::IO::Options options;
    if (params.binary && format != MeshFormat::Obj)
        options += OpenMesh::IO::Options::Binary;
    write_file_atomically(path, [&](const std::filesystem::path& tmp) {
        return OpenMesh::IO::write_mesh(om, tmp.string(), options);
    });
}

IsoMesh read_mesh(const std::filesystem::path& path) {
    IsoMesh m;
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError("cannot read mesh '" + path.string() +
                      "': no such file");
    if (!OpenMesh::IO::read_mesh(m, path.string()))
        throw IoError("cannot read mesh '" + path.string() + "'");
    return m;
}

}  // namespace isoray
