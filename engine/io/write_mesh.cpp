#include "engine/io/write_mesh.h"

#include <CGAL/Simple_cartesian.h>
#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/IO/exporter/BaseExporter.hh>
#include <algorithm>
#include <array>
#include <cctype>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "engine/io/atomic_file.h"
#include "engine/io/detail/write_soup.h"
#include "engine/io/write_gltf.h"
#include "engine/exceptions.h"

namespace isoray {
namespace {

namespace omio = OpenMesh::IO;
using OpenMesh::EdgeHandle;
using OpenMesh::FaceHandle;
using OpenMesh::HalfedgeHandle;
using OpenMesh::Vec2f;
using OpenMesh::Vec3d;
using OpenMesh::Vec3f;
using OpenMesh::Vec3uc;
using OpenMesh::Vec3ui;
using OpenMesh::Vec4f;
using OpenMesh::Vec4uc;
using OpenMesh::Vec4ui;
using OpenMesh::VertexHandle;
using Status = OpenMesh::Attributes::StatusInfo;

// Serves an IndexedMesh to OpenMesh's writers without building a half-edge
// mesh. Faces are the triangles, then the quads; with `split_quads` each quad
// q is the two triangles (q0 q1 q2), (q0 q2 q3) in its place. Every value is
// what OpenMesh's ExporterT<IsoMesh> returns for to_openmesh(mesh) (Vec3d
// points, no normals, colours, texcoords or status), so the bytes match.
class IndexedMeshExporter final : public omio::BaseExporter {
public:
    IndexedMeshExporter(const IndexedMesh& mesh, bool split_quads)
        : mesh_(mesh), quad_faces_(split_quads ? 2 : 1) {}

    Vec3f point(VertexHandle v) const override {
        const Eigen::Vector3d& p = at(v);
        return {float(p.x()), float(p.y()), float(p.z())};
    }
    Vec3d pointd(VertexHandle v) const override {
        const Eigen::Vector3d& p = at(v);
        return {p.x(), p.y(), p.z()};
    }
    bool is_point_double() const override { return true; }
    bool is_normal_double() const override { return true; }
    // The OBJ writer asks for these on every vertex even with no option set.
    Vec3f normal(VertexHandle) const override { return {0, 0, 0}; }
    Vec3d normald(VertexHandle) const override { return {0, 0, 0}; }
    Vec3uc color(VertexHandle) const override { return {0, 0, 0}; }
    Vec4uc colorA(VertexHandle) const override { return {0, 0, 0, 0}; }
    Vec3ui colori(VertexHandle) const override { return {0, 0, 0}; }
    Vec4ui colorAi(VertexHandle) const override { return {0, 0, 0, 0}; }
    Vec3f colorf(VertexHandle) const override { return {0, 0, 0}; }
    Vec4f colorAf(VertexHandle) const override { return {0, 0, 0, 0}; }
    Vec2f texcoord(VertexHandle) const override { return {0, 0}; }
    Vec2f texcoord(HalfedgeHandle) const override { return {0, 0}; }
    Status status(VertexHandle) const override { return {}; }

    unsigned int get_vhandles(FaceHandle f,
                              std::vector<VertexHandle>& out) const override {
        out.clear();
        const std::size_t i = std::size_t(f.idx());
        const std::size_t nt = mesh_.triangles.size();
        if (i < nt) {
            for (std::uint32_t v : mesh_.triangles[i]) out.emplace_back(int(v));
        } else if (quad_faces_ == 1) {
            for (std::uint32_t v : mesh_.quads[i - nt])
                out.emplace_back(int(v));
        } else {
            const auto& q = mesh_.quads[(i - nt) / 2];
            const bool second = (i - nt) % 2 == 1;
            for (std::uint32_t v :
                 {q[0], q[second ? 2u : 1u], q[second ? 3u : 2u]})
                out.emplace_back(int(v));
        }
        return unsigned(out.size());
    }
    // No half-edges exist; only writers of texcoords per half-edge ask.
    HalfedgeHandle getHeh(FaceHandle, VertexHandle) const override {
        return HalfedgeHandle();
    }
    unsigned int get_face_texcoords(std::vector<Vec2f>& out) const override {
        out.clear();
        return 0;
    }
    // The STL writers compute the facet normal from the points themselves
    // when has_face_normals() is false, as it is for IsoMesh.
    Vec3f normal(FaceHandle) const override { return {0, 0, 0}; }
    Vec3d normald(FaceHandle) const override { return {0, 0, 0}; }
    Vec3uc color(FaceHandle) const override { return {0, 0, 0}; }
    Vec4uc colorA(FaceHandle) const override { return {0, 0, 0, 0}; }
    Vec3ui colori(FaceHandle) const override { return {0, 0, 0}; }
    Vec4ui colorAi(FaceHandle) const override { return {0, 0, 0, 0}; }
    Vec3f colorf(FaceHandle) const override { return {0, 0, 0}; }
    Vec4f colorAf(FaceHandle) const override { return {0, 0, 0, 0}; }
    Status status(FaceHandle) const override { return {}; }

    Vec3uc color(EdgeHandle) const override { return {0, 0, 0}; }
    Vec4uc colorA(EdgeHandle) const override { return {0, 0, 0, 0}; }
    Vec3ui colori(EdgeHandle) const override { return {0, 0, 0}; }
    Vec4ui colorAi(EdgeHandle) const override { return {0, 0, 0, 0}; }
    Vec3f colorf(EdgeHandle) const override { return {0, 0, 0}; }
    Vec4f colorAf(EdgeHandle) const override { return {0, 0, 0, 0}; }
    Status status(EdgeHandle) const override { return {}; }

    // Only the OM format (never chosen here) walks half-edges.
    int get_halfedge_id(VertexHandle) override { return -1; }
    int get_halfedge_id(FaceHandle) override { return -1; }
    int get_next_halfedge_id(HalfedgeHandle) override { return -1; }
    int get_to_vertex_id(HalfedgeHandle) override { return -1; }
    int get_face_id(HalfedgeHandle) override { return -1; }
    Status status(HalfedgeHandle) const override { return {}; }

    // The PLY writer dereferences kernel() unconditionally to list custom
    // (persistent) properties; an empty kernel has none, like IsoMesh.
    const OpenMesh::BaseKernel* kernel() override { return &no_properties_; }

    std::size_t n_vertices() const override {
        return mesh_.points_world.size();
    }
    std::size_t n_faces() const override {
        return mesh_.triangles.size() + quad_faces_ * mesh_.quads.size();
    }
    // No writer for PLY, OBJ, OFF or STL reads the edge count (the OFF
    // header's edge field is written as 0), so it is not computed.
    std::size_t n_edges() const override { return 0; }

private:
    const Eigen::Vector3d& at(VertexHandle v) const {
        return mesh_.points_world[std::size_t(v.idx())];
    }

    const IndexedMesh& mesh_;
    const std::size_t quad_faces_;  // faces per quad: 1, or 2 when split
    const OpenMesh::BaseKernel no_properties_;
};

}  // namespace

MeshFormat mesh_format_for(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::ranges::transform(ext, ext.begin(), [](unsigned char c) {
        return char(std::tolower(c));
    });
    if (ext == ".ply") return MeshFormat::Ply;
    if (ext == ".obj") return MeshFormat::Obj;
    if (ext == ".off") return MeshFormat::Off;
    if (ext == ".stl") return MeshFormat::Stl;
    if (ext == ".glb") return MeshFormat::Glb;
    throw UsageError("unknown output extension '" + path.extension().string() +
                     "' in '" + path.string() +
                     "' (expected .ply, .obj, .off, .stl or .glb)");
}

namespace {

// The points copied into CGAL's point type (it sets PLY's property type);
// the faces handed over as they are when the mesh has one kind, else as
// SoupFaces: the writer's copy of a mesh is its points and at most 20
// bytes a face.
template <class Point>
bool write_mesh_soup(const IndexedMesh& mesh, const std::filesystem::path& path,
                MeshFormat format, bool binary) {
    std::vector<Point> points;
    points.reserve(mesh.points_world.size());
    for (const Eigen::Vector3d& p : mesh.points_world)
        points.emplace_back(p.x(), p.y(), p.z());
    if (mesh.quads.empty()) return detail::write_soup(points, mesh.triangles, path, format, binary);
    if (mesh.triangles.empty()) return detail::write_soup(points, mesh.quads, path, format, binary);
    std::vector<detail::SoupFace> faces;
    faces.reserve(mesh.triangles.size() + mesh.quads.size());
    for (const auto& t : mesh.triangles) faces.push_back({{t[0], t[1], t[2], 0}, 3});
    for (const auto& q : mesh.quads) faces.push_back({q, 4});
    return detail::write_soup(points, faces, path, format, binary);
}

}  // namespace

void write_mesh(const IndexedMesh& mesh, const std::filesystem::path& path,
                const WriteMeshParams& params) {
    const MeshFormat format = mesh_format_for(path);
    if (format == MeshFormat::Glb) {
        const GltfNode node{.name = "mesh", .mesh = &mesh, .normals = {}};
        write_glb(std::span(&node, 1), path);
        return;
    }
    const bool doubles = params.precision == CoordinatePrecision::Double &&
                         format != MeshFormat::Stl;
    using DoublePoint = CGAL::Simple_cartesian<double>::Point_3;
    using FloatPoint = CGAL::Simple_cartesian<float>::Point_3;
    if (format == MeshFormat::Ply || doubles) {
        write_file_atomically(path, [&](const std::filesystem::path& tmp) {
            return doubles ? write_mesh_soup<DoublePoint>(mesh, tmp, format, params.binary)
                           : write_mesh_soup<FloatPoint>(mesh, tmp, format, params.binary);
        });
        return;
    }
    // OpenMesh: float32 OBJ and OFF, and STL (float32 by its format; it
    // holds triangles only, so quads are split). OFF is text: OpenMesh's
    // binary OFF is little endian where Geomview's format is big endian,
    // and CGAL's reader (isoray score's) takes the latter.
    IndexedMeshExporter exporter(mesh, format == MeshFormat::Stl);
    omio::Options options;
    if (params.binary && format == MeshFormat::Stl)
        options += omio::Options::Binary;
    // Text with every digit of a float32 (its round trip is exact).
    const std::streamsize digits = std::numeric_limits<float>::max_digits10;
    write_file_atomically(path, [&](const std::filesystem::path& tmp) {
        return omio::IOManager().write(tmp.string(), exporter, options, digits);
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
