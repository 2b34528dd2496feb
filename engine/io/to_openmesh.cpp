#include "engine/io/to_openmesh.h"

#include <vector>

namespace isoray {

ToOpenMeshResult to_openmesh(const IndexedMesh& in) {
    ToOpenMeshResult out;
    IsoMesh& m = out.mesh;
    m.reserve(in.points_world.size(), 3 * in.face_count(), in.face_count());
    std::vector<IsoMesh::VertexHandle> vh;
    vh.reserve(in.points_world.size());
    for (const Eigen::Vector3d& p : in.points_world)
        vh.push_back(m.add_vertex(IsoMesh::Point(p.x(), p.y(), p.z())));

    std::vector<IsoMesh::VertexHandle> face;
    auto add = [&](const auto& idx) {
        face.clear();
        for (std::uint32_t i : idx) face.push_back(vh[i]);
        if (m.add_face(face).is_valid()) return;
        ++out.stats.faces_split_off;
        for (auto& h : face) {
            // Copy first: add_vertex may reallocate the point array that
            // m.point(h) refers into.
            const IsoMesh::Point p = m.point(h);
            h = m.add_vertex(p);
        }
        m.add_face(face);
    };
    for (const auto& t : in.triangles) add(t);
    for (const auto& q : in.quads) add(q);
    return out;
}

IndexedMesh from_openmesh(const IsoMesh& m) {
    IndexedMesh out;
    out.points_world.reserve(m.n_vertices());
    for (const auto v : m.vertices()) {
        const IsoMesh::Point& p = m.point(v);
        out.points_world.emplace_back(p[0], p[1], p[2]);
    }
    std::vector<std::uint32_t> idx;
    for (const auto f : m.faces()) {
        idx.clear();
        for (const auto v : m.fv_range(f)) idx.push_back(std::uint32_t(v.idx()));
        if (idx.size() == 4) {
            out.quads.push_back({idx[0], idx[1], idx[2], idx[3]});
            continue;
        }
        for (std::size_t i = 1; i + 1 < idx.size(); ++i)
            out.triangles.push_back({idx[0], idx[i], idx[i + 1]});
    }
    return out;
}

}  // namespace isoray
