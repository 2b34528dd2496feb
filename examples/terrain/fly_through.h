#pragma once
// A camera path over the terrain and what flying it costs, frame by frame.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "terrain_field.h"
#include "terrain_world.h"

namespace terrain {

// `frames` positions on an ellipse around the terrain's centre, a third of
// its extent out, a tenth of the grid's height above its highest ground.
std::vector<Eigen::Vector3d> circuit(const TerrainField& field, int frames);

// A camera path file: one position "x y z" (world metres) a line; blank
// lines and lines starting with '#' are skipped. Throws isoray::IoError if
// unreadable, isoray::UsageError naming the line for anything else.
std::vector<Eigen::Vector3d> read_camera_path(const std::filesystem::path& path);

struct FlyStep {
    Eigen::Vector3d camera = Eigen::Vector3d::Zero();
    FrameReport report;
};

}  // namespace terrain
