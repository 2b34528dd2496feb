#pragma once
// Edit scripts: one edit, or one stroke of evenly spaced edits, a line
// (docs/sculpt.md):
//
//   MODE SHAPE X Y Z [to X Y Z steps N] KEY=VALUE...
//
// MODE is add, subtract, smooth or set; SHAPE sphere (radius=R) or box
// (half=HX,HY,HZ); positions are voxels; blend=B (add, subtract) and
// strength=S (smooth) are optional. A stroke places N ≥ 2 edits from the
// first position to the second, both included. `player X Y Z` moves the
// player (the level of detail's centre, SculptWorld::move_player). '#'
// starts a comment.

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

#include "brush.h"

namespace sculpt {

struct ScriptEdit {
    bool player = false;  // a move of the player to `at`, not an edit
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    Brush brush;
    int line = 0;  // of the script, from 1
};

// Throws isoray::UsageError "NAME:LINE: what is wrong" for a malformed
// line or a bad brush (check() with `truncation`).
std::vector<ScriptEdit> parse_script(std::istream& in, const std::string& name,
                                     double truncation);
// The same from a file; isoray::UsageError too if it cannot be opened.
std::vector<ScriptEdit> read_script(const std::filesystem::path& path, double truncation);

}  // namespace sculpt
