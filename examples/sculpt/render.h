#pragma once
// A picture of the world from above its south-west corner, rendered by
// the examples' OSMesa renderer: coloured by height, chunks in a faint
// checkerboard, the chunks an edit remeshed tinted warm.

#include <cstddef>
#include <filesystem>
#include <vector>

#include "sculpt_world.h"

namespace sculpt {

// `edited[b]`: chunk b was remeshed by an edit (may be empty).
void render_png(const SculptWorld& world, const std::vector<char>& edited,
                const std::filesystem::path& path, int width = 1280, int height = 800);

}  // namespace sculpt
