// libFuzzer target: the mesh reader of `isoray score` (CGAL soup readers).
//
// Input: byte 0 picks the extension (b % 4: .ply .obj .off .stl); the rest
// is the file. A mesh that is read must only reference its own vertices.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "engine/io/read_polygon_soup.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
    if (size == 0) return 0;
    using namespace isoray;
    static constexpr const char* kNames[4] = {"fuzz.ply", "fuzz.obj",
                                              "fuzz.off", "fuzz.stl"};
    const auto path = fuzz::write_scratch(
        kNames[data[0] % 4],
        std::string_view(reinterpret_cast<const char*>(data) + 1, size - 1));
    return fuzz::rejecting_documented_errors([&] {
        const PolygonSoupResult r = read_polygon_soup(path);
        const std::size_t n = r.mesh.points_world.size();
        for (const auto& t : r.mesh.triangles)
            for (auto v : t)
                if (v >= n) std::abort();
        for (const auto& q : r.mesh.quads)
            for (auto v : q)
                if (v >= n) std::abort();
    });
}
