#include "fly_through.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "engine/exceptions.h"

namespace terrain {

std::vector<Eigen::Vector3d> circuit(const TerrainField& field, int frames) {
    const auto& g = field.geometry();
    const Eigen::Vector3d extent = (g.dims.cast<double>().array() - 1) * g.spacing_world.array();
    const Eigen::Vector3d centre = g.origin_world + extent / 2;
    double top = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < g.dims.y(); j += 4)
        for (int i = 0; i < g.dims.x(); i += 4)
            top = std::max(top, field.ground(i * field.voxel(), j * field.voxel()));
    std::vector<Eigen::Vector3d> path;
    for (int s = 0; s < frames; ++s) {
        const double a = 2 * std::numbers::pi * s / frames;
        path.emplace_back(centre.x() + extent.x() / 3 * std::cos(a),
                          centre.y() + extent.y() / 3 * std::sin(a), top + extent.z() / 10);
    }
    return path;
}

std::vector<Eigen::Vector3d> read_camera_path(const std::filesystem::path& path) {
    std::ifstream in(path);
    if (!in) throw isoray::IoError("cannot read camera path '" + path.string() + "'");
    std::vector<Eigen::Vector3d> out;
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
        const auto first = line.find_first_not_of(" \t\r");
        if (first == std::string::npos || line[first] == '#') continue;
        std::istringstream s(line);
        Eigen::Vector3d p;
        std::string rest;
        if (!(s >> p.x() >> p.y() >> p.z()) || (s >> rest) || !p.allFinite())
            throw isoray::UsageError("camera path '" + path.string() + "' line " +
                                     std::to_string(n) + ": expected three finite numbers "
                                     "x y z, got '" + line + "'");
        out.push_back(p);
    }
    if (out.empty())
        throw isoray::UsageError("camera path '" + path.string() + "' holds no position");
    return out;
}

}  // namespace terrain
