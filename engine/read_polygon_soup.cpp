#include "engine/read_polygon_soup.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <limits>
#include <string>
#include <system_error>
#include <vector>

#include "engine/exceptions.h"

namespace isoray {

PolygonSoupResult read_polygon_soup(const std::filesystem::path& path) {
    using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl")
        throw UsageError("cannot read mesh '" + path.string() +
                         "': unknown extension (expected .ply .obj .off .stl)");
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec))
        throw IoError("cannot read mesh '" + path.string() +
                      "': no such file");

    // 1. Parse with CGAL's soup readers (no merging, no repair).
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    const std::string name = path.string();
    bool ok = false;
    if (ext == ".ply") ok = CGAL::IO::read_PLY(name, points, polygons);
    else if (ext == ".obj") ok = CGAL::IO::read_OBJ(name, points, polygons);
    else if (ext == ".off") ok = CGAL::IO::read_OFF(name, points, polygons);
    else ok = CGAL::IO::read_STL(name, points, polygons);
    if (!ok)
        throw IoError("cannot read mesh '" + path.string() +
                      "': not a readable " + ext.substr(1) + " file");
    if (points.size() >= std::numeric_limits<std::uint32_t>::max())
        throw InvalidInput("mesh '" + path.string() + "' has too many vertices");

    // 2. Copy into an IndexedMesh: triangles, quads, fans for larger faces.
    PolygonSoupResult r;
    r.mesh.points_world.reserve(points.size());
    for (const Point& p : points) r.mesh.points_world.emplace_back(p.x(), p.y(), p.z());
    for (const auto& f : polygons) {
        for (std::size_t v : f)
            if (v >= points.size())
                throw InvalidInput("mesh '" + path.string() +
                                   "': a face references vertex " +
                                   std::to_string(v) + " of " +
                                   std::to_string(points.size()));
        const auto id = [&](std::size_t i) { return std::uint32_t(f[i]); };
        if (f.size() < 3) {
            ++r.stats.dropped_faces;
        } else if (f.size() == 3) {
            r.mesh.triangles.push_back({id(0), id(1), id(2)});
        } else if (f.size() == 4) {
            r.mesh.quads.push_back({id(0), id(1), id(2), id(3)});
        } else {
            ++r.stats.fanned_polygons;
            for (std::size_t i = 1; i + 1 < f.size(); ++i)
                r.mesh.triangles.push_back({id(0), id(i), id(i + 1)});
        }
    }
    return r;
}

}  // namespace isoray
