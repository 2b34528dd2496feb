// Where a mesh's self-intersections come from: meshes each input with the
// uniform dual mesher, finds the intersecting face pairs with score_quality's
// exact (CGAL) test, and sorts every pair by the faces' kinds and the cells
// their vertices belong to. A diagnostic for the self-intersection work, not
// a benchmark: it prints one markdown table per input and exits 0.
//
//   isoray_census_self_intersections [--diagonal] [--quads] [--cells] [--embedded] SPEC ISO [SPEC ISO ...]
//
// SPEC is anything read_volume takes (a .nhdr, gen:...). A face is "inner"
// when all its vertices belong to one cell (the fans and pillows of split
// components), "dual" when they span several (a quad around a lattice edge,
// or its two triangles), "box" when one is a crossing on the volume's box.
// An inner face's cell is named by its configuration (classify_cell).

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/cell/classify_cell.h"
#include "engine/cell/cube.h"
#include "engine/uniform/detail/fine_mesh.h"
#include "engine/uniform/dual_contour.h"
#include "engine/io/read_volume.h"
#include "engine/quality/score_quality.h"
#include "engine/uniform/triangulate_cells.h"

namespace {

using namespace isoray;

struct FaceInfo {
    std::set<std::int64_t> cells;  // detail::kNoCell for a box crossing
};

std::vector<FaceInfo> face_infos(const detail::FineMesh& r) {
    std::vector<FaceInfo> out;
    const auto add = [&](const auto& face) {
        FaceInfo f;
        for (std::uint32_t v : face) f.cells.insert(r.vertex_cell[v]);
        out.push_back(std::move(f));
    };
    for (const auto& t : r.mesh.triangles) add(t);
    for (const auto& q : r.mesh.quads) add(q);
    return out;
}

std::string kind(const FaceInfo& f) {
    if (f.cells.count(detail::kNoCell)) return "box";
    return f.cells.size() == 1 ? "inner" : "dual";
}

// Chebyshev distance, in cells, between the nearest cells of two faces.
long cell_gap(const FaceInfo& a, const FaceInfo& b, const Eigen::Vector3i& n) {
    long best = 1L << 30;
    for (std::int64_t c : a.cells)
        for (std::int64_t d : b.cells) {
            if (c == detail::kNoCell || d == detail::kNoCell) continue;
            const long ci = c % n.x(), cj = c / n.x() % n.y(), ck = c / n.x() / n.y();
            const long di = d % n.x(), dj = d / n.x() % n.y(), dk = d / n.x() / n.y();
            best = std::min(best, std::max({std::labs(ci - di), std::labs(cj - dj),
                                            std::labs(ck - dk)}));
        }
    return best;
}

std::string configuration_of(const VolumeView& v, double iso, std::int64_t c,
                             const Eigen::Vector3i& n) {
    if (c == detail::kNoCell) return "box";
    const int i = int(c % n.x()), j = int(c / n.x() % n.y()), k = int(c / n.x() / n.y());
    CellCorners corners;
    corners.isovalue = iso;
    for (int q = 0; q < 8; ++q) {
        const auto& o = cube::kCornerOffset[std::size_t(q)];
        corners.value[std::size_t(q)] = v.value(i + o[0], j + o[1], k + o[2]);
    }
    return std::string(classify_cell(corners).configuration_name());
}

void print_quality(const QualityReport& q) {
    const auto& t = q.topology;
    std::printf("closed %s, non-manifold edges %zu, vertices %zu, components %zu, "
                "chi %lld, zero-area %zu; min angle < 10°: %.2f %%, mean min angle %.2f°\n",
                t.boundary_edges == 0 ? "yes" : "no", t.non_manifold_edges,
                t.non_manifold_vertices, t.components, t.euler_characteristic,
                t.zero_area_faces, q.shape.percent_min_angle_below_10,
                q.shape.min_angle_deg.mean);
}

void census(const std::string& spec, double iso, PlacementMode placement,
            FaceKind faces, bool embedded) {
    const LoadedVolume in = read_volume(spec);
    const VolumeView v = in.volume.view();
    const detail::FineMesh r = detail::dual_contour_with_cells(
        v, {.isovalue = iso, .placement = placement, .faces = faces,
            .embedded = embedded});
    const QualityReport q = score_quality(r.mesh, {});
    const std::vector<FaceInfo> info = face_infos(r);
    const Eigen::Vector3i n = v.dims() - Eigen::Vector3i::Ones();
    std::map<std::string, std::size_t> by_kind, by_config;
    for (const auto& [a, b] : q.self_intersections.pairs) {
        const FaceInfo &fa = info[a], &fb = info[b];
        std::string ka = kind(fa), kb = kind(fb);
        if (kb < ka) std::swap(ka, kb);
        std::set<std::int64_t> shared;
        std::set_intersection(fa.cells.begin(), fa.cells.end(), fb.cells.begin(),
                              fb.cells.end(), std::inserter(shared, shared.end()));
        const long gap = cell_gap(fa, fb, n);
        const std::string where =
            !shared.empty() ? "sharing a cell"
                            : "cells " + std::to_string(gap) + " apart";
        ++by_kind[ka + "–" + kb + ", " + where];
        // An inner face belongs to the split component of its one cell.
        for (const FaceInfo* f : {&fa, &fb})
            if (kind(*f) == "inner")
                ++by_config[configuration_of(v, iso, *f->cells.begin(), n)];
        if (embedded) {
            // Edge points have no cell: name every cell both faces use.
            std::set<std::string> names;
            for (const FaceInfo* f : {&fa, &fb})
                for (std::int64_t c : f->cells)
                    if (c != detail::kNoCell) names.insert(configuration_of(v, iso, c, n));
            std::string key = "cells of the pair:";
            for (const auto& x : names) key += " " + x;
            ++by_config[key];
        }
    }
    std::printf("\n### %s at iso %g (%s, %s)\n\n", spec.c_str(), iso,
                placement == PlacementMode::Diagonal ? "diagonal" : "projected",
                faces == FaceKind::Quads ? "quads" : "triangles");
    std::printf("%zu faces, %zu intersecting pairs, %zu tie vertices, %zu shallow; "
                "embedded: %zu edge points, %zu chord diamonds, tangled pillows %zu (left %zu)\n",
                info.size(), q.self_intersections.intersecting_face_pairs,
                r.stats.tie_vertices, r.stats.shallow_tie_vertices, r.stats.edge_points,
                r.stats.chord_diamonds, r.stats.tangled_pillows, r.stats.tangled_pillows_left);
    print_quality(q);
    std::printf("\n");
    std::printf("| face kinds, where | pairs |\n|---|---:|\n");
    for (const auto& [k, count] : by_kind) std::printf("| %s | %zu |\n", k.c_str(), count);
    std::printf("\n| configuration of an inner face's cell | faces in pairs |\n|---|---:|\n");
    for (const auto& [k, count] : by_config) std::printf("| %s | %zu |\n", k.c_str(), count);
}

// The cell-local cone mesh (triangulate_cells): pairs sorted by the
// configurations of the cells whose vertices the two faces use.
void census_cells(const std::string& spec, double iso, PlacementMode placement) {
    const LoadedVolume in = read_volume(spec);
    const VolumeView v = in.volume.view();
    const TriangulateCellsResult r =
        triangulate_cells(v, {.isovalue = iso, .placement = placement});
    const QualityReport q = score_quality(r.mesh, {});
    const Eigen::Vector3i n = v.dims() - Eigen::Vector3i::Ones();
    std::map<std::string, std::size_t> by_config;
    const auto cells_of = [&](std::size_t f) {
        std::set<std::int64_t> c;
        for (std::uint32_t x : r.mesh.triangles[f])
            if (r.vertex_cell[x] >= 0) c.insert(r.vertex_cell[x]);
        return c;
    };
    for (const auto& [a, b] : q.self_intersections.pairs) {
        const auto ca = cells_of(a), cb = cells_of(b);
        std::set<std::string> names;
        for (auto c : ca) names.insert(configuration_of(v, iso, c, n));
        for (auto c : cb) names.insert(configuration_of(v, iso, c, n));
        std::set<std::int64_t> shared;
        std::set_intersection(ca.begin(), ca.end(), cb.begin(), cb.end(),
                              std::inserter(shared, shared.end()));
        std::string key = shared.empty() ? "different cells: " : "one cell: ";
        for (const auto& s : names) key += s + " ";
        ++by_config[key];
    }
    const auto& s = r.stats;
    std::printf("\n### %s at iso %g (cell cones, %s)\n\n", spec.c_str(), iso,
                placement == PlacementMode::Diagonal ? "diagonal" : "projected");
    std::printf("%zu triangles, %zu intersecting pairs; cell vertices %zu, edge points %zu, "
                "face points %zu real / %zu virtual, failures %zu, tunnel cells %zu, "
                "shallow %zu\n",
                r.mesh.triangles.size(), q.self_intersections.intersecting_face_pairs,
                s.cell_vertices, s.edge_points, s.face_points, s.virtual_face_points,
                s.face_point_failures, s.tunnel_cells, s.shallow_vertices);
    print_quality(q);
    {
        // Triangles under 10° by kind: cell vertices in the triangle.
        std::array<std::size_t, 4> all{}, thin{};
        for (const auto& t : r.mesh.triangles) {
            int cv = 0;
            for (std::uint32_t x : t) cv += r.vertex_cell[x] >= 0;
            const auto& P = r.mesh.points_world;
            double m = 180;
            for (int k = 0; k < 3; ++k) {
                const Eigen::Vector3d u = P[t[(k + 1) % 3]] - P[t[k]];
                const Eigen::Vector3d w = P[t[(k + 2) % 3]] - P[t[k]];
                m = std::min(m, std::atan2(u.cross(w).norm(), u.dot(w)) * 180 / M_PI);
            }
            ++all[std::size_t(cv)];
            thin[std::size_t(cv)] += m < 10;
        }
        for (int k = 0; k < 4; ++k)
            if (all[std::size_t(k)])
                std::printf("triangles with %d cell vertices: %zu, %zu under 10°\n", k,
                            all[std::size_t(k)], thin[std::size_t(k)]);
    }
    std::printf("\n| pair: cells, configurations | pairs |\n|---|---:|\n");
    for (const auto& [k, count] : by_config) std::printf("| %s | %zu |\n", k.c_str(), count);
}

}  // namespace

int main(int argc, char** argv) {
    PlacementMode placement = PlacementMode::Projected;
    FaceKind faces = FaceKind::Triangles;
    bool cells = false, embedded = false;
    std::vector<std::string> args(argv + 1, argv + argc);
    std::vector<std::string> rest;
    for (const std::string& a : args) {
        if (a == "--diagonal") placement = PlacementMode::Diagonal;
        else if (a == "--quads") faces = FaceKind::Quads;
        else if (a == "--cells") cells = true;
        else if (a == "--embedded") embedded = true;
        else rest.push_back(a);
    }
    if (rest.empty() || rest.size() % 2 != 0) {
        std::fprintf(stderr, "usage: %s [--diagonal] [--quads] [--cells] [--embedded] SPEC ISO [SPEC ISO ...]\n",
                     argv[0]);
        return 2;
    }
    for (std::size_t i = 0; i < rest.size(); i += 2)
        if (cells) census_cells(rest[i], std::stod(rest[i + 1]), placement);
        else census(rest[i], std::stod(rest[i + 1]), placement, faces, embedded);
    return 0;
}
