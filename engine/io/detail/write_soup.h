#pragma once
// Internal to the mesh writers: PLY in both precisions, and OBJ and OFF
// with doubles, through CGAL's polygon-soup writers. The point type sets
// PLY's property type (`double` or `float` x, y, z) and text gets every
// digit of it. The ranges may be vectors or views of records in files
// (write_streamed_mesh.cpp): the writers ask only size(), begin() + i and
// the element.

#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>

#include "engine/io/write_mesh.h"

namespace isoray::detail {

// A face of a mesh with both triangles and quads, as the soup writers read
// it (size() and operator[]): 20 bytes where a std::vector per face costs a
// heap block of its own.
struct SoupFace {
    std::array<std::uint32_t, 4> v{};
    std::uint32_t n = 0;
    std::size_t size() const { return n; }
    std::uint32_t operator[](std::size_t i) const { return v[i]; }
};

template <class Points, class Faces>
bool write_soup(const Points& points, const Faces& faces, const std::filesystem::path& path,
                MeshFormat format, bool binary) {
    binary = binary && format == MeshFormat::Ply;  // OBJ and OFF: text
    std::ofstream out(path, binary ? std::ios::binary : std::ios::out);
    if (binary) CGAL::IO::set_mode(out, CGAL::IO::BINARY);
    using Point = typename Points::value_type;
    using Coordinate = typename CGAL::Kernel_traits<Point>::Kernel::FT;
    const auto np =
        CGAL::parameters::stream_precision(std::numeric_limits<Coordinate>::max_digits10);
    const bool written = format == MeshFormat::Ply   ? CGAL::IO::write_PLY(out, points, faces, np)
                         : format == MeshFormat::Obj ? CGAL::IO::write_OBJ(out, points, faces, np)
                                                     : CGAL::IO::write_OFF(out, points, faces, np);
    return written && out.flush().good();
}

}  // namespace isoray::detail
