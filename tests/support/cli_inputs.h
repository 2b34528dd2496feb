#pragma once
// What the command-line suites share: a path quoted for the shell, a file's
// bytes, and a generated volume written as a raw file with the flags that
// read it back.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "engine/volume/generate_volume.h"

namespace isoray::test {

// Built by appending: GCC 12 reports a false -Wrestrict on the equivalent
// chain of operator+.
inline std::string quoted(const std::filesystem::path& p) {
    std::string s(1, '\'');
    s += p.string();
    s += '\'';
    return s;
}

inline std::string file_bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in),
            std::istreambuf_iterator<char>()};
}

// generate_volume(spec) written to `path`; returns the --in, --dims and
// --dtype flags for it.
inline std::string write_raw(const std::string& spec,
                             const std::filesystem::path& path) {
    const GeneratedVolume g = generate_volume(spec);
    const auto bytes = g.volume.bytes();
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               std::streamsize(bytes.size()));
    const Eigen::Vector3i d = g.volume.view().dims();
    return "--in " + quoted(path) + " --dims " + std::to_string(d.x()) + " " +
           std::to_string(d.y()) + " " + std::to_string(d.z()) + " --dtype " +
           std::string(dtype_name(g.volume.view().dtype));
}

}  // namespace isoray::test
