#pragma once
// The options of `isoray mesh`, shared by its whole-volume path (main.cpp)
// and its streamed one (stream_command.cpp, --max-memory).

#include <cstddef>
#include <optional>
#include <string>

#include "input_options.h"

namespace isoray::cli {

struct MeshOptions {
    InputOptions input;
    std::optional<double> iso;
    std::string out;
    std::string method = "dual";
    std::string placement = "projected";
    std::string faces = "triangles";
    bool close_boundary = false;
    bool allow_crossings = false;
    std::optional<double> adaptive;
    std::optional<double> simplify;
    std::optional<double> min_feature;
    int brick = 0;
    int threads = 0;
    std::string stats_json;
    bool ascii = false;
    bool single = false;
    std::size_t max_memory = 0;  // bytes, the whole process's; 0: the volume is read whole
};

}  // namespace isoray::cli
