#include "engine/io/read_polygon_soup.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include "engine/exceptions.h"

namespace isoray {

namespace {

using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
using Polygons = std::vector<std::vector<std::size_t>>;

[[noreturn]] void unreadable(const std::filesystem::path& p,
                             const std::string& why) {
    throw IoError("cannot read mesh '" + p.string() + "': " + why);
}

// ------------------------------------------------------------------ PLY
//
// CGAL's PLY reader trusts the file's counts: a list length is passed
// straight to std::vector::resize (a binary face whose uint32 length reads
// 4·10⁹ asks for 16 GB) and an element's item count bounds a loop. This
// walk checks every element count and list length against the bytes that
// are left before CGAL reads the file; it reads nothing into memory.

struct PlyProperty {
    bool list = false;
    std::size_t count_size = 0;  //!< bytes of a list length (lists only)
    bool count_signed = false;
    std::size_t value_size = 0;  //!< bytes of a value (or list item)
    std::string type;            //!< a scalar's type name (empty for lists)
    std::string name;
};

struct PlyElement {
    std::string name;
    std::uint64_t count = 0;
    std::vector<PlyProperty> properties;
};

//! Bytes of a PLY scalar type name, 0 for an unknown name; `is_signed` is
//! set for the signed integer types.
std::size_t ply_type_size(const std::string& t, bool& is_signed) {
    is_signed = t == "char" || t == "int8" || t == "short" || t == "int16" ||
                t == "int" || t == "int32";
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16")
        return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" ||
        t == "float" || t == "float32")
        return 4;
    if (t == "double" || t == "float64") return 8;
    return 0;
}

void check_ply(const std::filesystem::path& path, std::uintmax_t file_size) {
    std::ifstream in(path, std::ios::binary);
    std::string line;
    const auto next_line = [&] {
        if (!std::getline(in, line)) unreadable(path, "PLY header has no end_header");
        if (!line.empty() && line.back() == '\r') line.pop_back();
    };
    next_line();
    if (line != "ply") unreadable(path, "it does not start with 'ply'");
    enum class Format { Ascii, Little, Big } format = Format::Ascii;
    bool have_format = false;
    std::vector<PlyElement> elements;
    for (;;) {
        next_line();
        std::istringstream words(line);
        std::string key;
        words >> key;
        if (key == "end_header") break;
        if (key == "format") {
            std::string f;
            words >> f;
            if (f == "ascii") format = Format::Ascii;
            else if (f == "binary_little_endian") format = Format::Little;
            else if (f == "binary_big_endian") format = Format::Big;
            else unreadable(path, "unknown PLY format '" + f + "'");
            have_format = true;
        } else if (key == "element") {
            PlyElement e;
            std::string count;
            words >> e.name >> count;
            const auto [end, ec] = std::from_chars(
                count.data(), count.data() + count.size(), e.count);
            if (ec != std::errc{} || end != count.data() + count.size())
                unreadable(path, "PLY element '" + e.name +
                                     "' has count '" + count +
                                     "', not a non-negative integer");
            // Every item takes at least one byte (ascii: one character).
            if (e.count > file_size)
                unreadable(path, "PLY header claims " + count + " " + e.name +
                                     " elements, more than the " +
                                     std::to_string(file_size) +
                                     " bytes of the file can hold");
            elements.push_back(std::move(e));
        } else if (key == "property") {
            if (elements.empty())
                unreadable(path, "PLY property before any element");
            PlyProperty prop;
            std::string type;
            words >> type;
            bool value_signed = false;
            if (type == "list") {
                std::string count_type, value_type;
                words >> count_type >> value_type >> prop.name;
                prop.list = true;
                prop.count_size = ply_type_size(count_type, prop.count_signed);
                prop.value_size = ply_type_size(value_type, value_signed);
                if (count_type == "float" || count_type == "float32" ||
                    count_type == "double" || count_type == "float64")
                    prop.count_size = 0;
                if (prop.count_size == 0 || prop.value_size == 0)
                    unreadable(path, "bad PLY list property '" + line + "'");
            } else {
                words >> prop.name;
                prop.type = type;
                prop.value_size = ply_type_size(type, value_signed);
                if (prop.value_size == 0)
                    unreadable(path, "unknown PLY property type '" + type + "'");
            }
            elements.back().properties.push_back(prop);
        }
        // comment, obj_info and other lines carry no counts.
    }
    if (!have_format) unreadable(path, "PLY header has no format line");

    // CGAL reads a vertex's x, y and z as float or double, and a
    // halfedge's source and target as uint, through a dynamic_cast it does
    // not check (a null dereference for any other type); it takes the first
    // property of each name.
    const auto require_type = [&](const PlyElement& e, const std::string& tag,
                                  std::initializer_list<std::string_view> types,
                                  std::string_view need) {
        for (const PlyProperty& prop : e.properties) {
            if (prop.name != tag) continue;
            if (prop.list ||
                std::find(types.begin(), types.end(), prop.type) == types.end())
                unreadable(path, "PLY " + e.name + " property '" + tag +
                                     "' is " +
                                     (prop.list ? "a list" : "of type " + prop.type) +
                                     ", need " + std::string(need));
            return;
        }
    };
    for (const PlyElement& e : elements) {
        if (e.name == "vertex" || e.name == "vertices")
            for (const char* tag : {"x", "y", "z"})
                require_type(e, tag, {"float", "float32", "double", "float64"},
                             "float or double");
        if (e.name == "halfedge")
            for (const char* tag : {"source", "target"})
                require_type(e, tag, {"uint", "uint32"}, "uint");
    }

    const std::uint64_t body_start = std::uint64_t(in.tellg());
    std::uint64_t left = file_size - std::min<std::uint64_t>(body_start, file_size);
    const auto truncated = [&](const PlyElement& e) {
        unreadable(path, "the PLY body ends inside the " + e.name +
                             " elements (truncated, or counts beyond the "
                             "file size)");
    };

    if (format == Format::Ascii) {
        std::string token;
        for (const PlyElement& e : elements) {
            if (e.count * std::max<std::size_t>(e.properties.size(), 1) > left)
                truncated(e);
            for (std::uint64_t i = 0; i < e.count; ++i)
                for (const PlyProperty& prop : e.properties) {
                    if (!(in >> token)) truncated(e);
                    if (!prop.list) continue;
                    std::uint64_t n = 0;
                    const auto [end, ec] = std::from_chars(
                        token.data(), token.data() + token.size(), n);
                    if (ec != std::errc{} || end != token.data() + token.size())
                        unreadable(path, "PLY " + e.name + " list length '" +
                                             token +
                                             "' is not a non-negative integer");
                    // Each value takes at least two characters ("0 ").
                    if (n > left / 2) truncated(e);
                    for (std::uint64_t k = 0; k < n; ++k)
                        if (!(in >> token)) truncated(e);
                }
        }
        return;
    }

    for (const PlyElement& e : elements) {
        std::uint64_t fixed = 0;
        bool has_list = false;
        for (const PlyProperty& prop : e.properties) {
            fixed += prop.list ? prop.count_size : prop.value_size;
            has_list = has_list || prop.list;
        }
        if (fixed != 0 && e.count > left / fixed) truncated(e);
        if (!has_list) {
            left -= e.count * fixed;
            in.seekg(std::streamoff(e.count * fixed), std::ios::cur);
            continue;
        }
        for (std::uint64_t i = 0; i < e.count; ++i)
            for (const PlyProperty& prop : e.properties) {
                const std::size_t head = prop.list ? prop.count_size : prop.value_size;
                if (head > left) truncated(e);
                std::array<unsigned char, 8> b{};
                if (!in.read(reinterpret_cast<char*>(b.data()), std::streamsize(head)))
                    truncated(e);
                left -= head;
                if (!prop.list) continue;
                // The length's bytes, most significant first.
                if (format == Format::Little)
                    std::reverse(b.begin(), b.begin() + std::ptrdiff_t(head));
                std::uint64_t n = 0;
                for (std::size_t k = 0; k < head; ++k) n = n << 8 | b[k];
                if (prop.count_signed && (b[0] & 0x80u))
                    unreadable(path, "PLY " + e.name + " has a negative list length");
                if (n > left / prop.value_size) truncated(e);
                left -= n * prop.value_size;
                in.seekg(std::streamoff(n * prop.value_size), std::ios::cur);
            }
    }
}

// ------------------------------------------------------------------ OFF
//
// CGAL's read_OFF resizes its point and face arrays to the header's counts
// and each face to its stated corner count, and converts an ascii face's
// numbers (read as doubles) to std::size_t unchecked (undefined behaviour
// for -1 or 1e300). The same reading is done here through CGAL's own OFF
// scanner, with those counts checked against the bytes left and the ascii
// face numbers checked to be non-negative integers in range.
//
// CGAL's header scanner itself computes in int from the counts: twice the
// edge count, and 2.1 times (vertices + faces + 10) converted to int, both
// undefined behaviour for large or negative counts (a binary count is any
// int32, and a negative vertex count becomes a huge std::size_t). So the
// header is first scanned here the same way, with wide integers, and its
// counts are checked before CGAL's scanner sees them.

struct OffHeader {
    bool binary = false;
    std::int64_t vertices = 0;
    std::int64_t faces = 0;
    std::int64_t edges = 0;
    std::uint64_t end = 0;  //!< offset of the first byte after the counts
};

//! Most vertices plus faces CGAL's header arithmetic holds in an int (it
//! computes 2.1 · (vertices + faces + 10)).
constexpr std::int64_t kMaxOffElements = 1'000'000'000;

//! Scans an OFF header as CGAL's operator>>(istream&, File_header_OFF&)
//! does, but reads the counts into 64-bit integers.
//! \throw IoError if CGAL would refuse the header too, or if a count is
//!        negative, beyond int range, or more than the file can hold.
OffHeader check_off_header(const std::filesystem::path& path,
                           std::uintmax_t file_size) {
    std::ifstream in(path, std::ios::binary);
    const auto malformed = [&](const std::string& why) {
        unreadable(path, "malformed OFF header (" + why + ")");
    };
    const auto skip_line = [&] {
        for (char c; in.get(c) && c != '\n';) {
        }
    };
    const auto is_digit = [](char c) { return c >= '0' && c <= '9'; };
    const auto is_alnum = [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) != 0;
    };
    // Comment lines before the keyword.
    char c = 0;
    while ((in >> c) && c == '#') skip_line();
    if (!in) malformed("no OFF keyword");
    // The keyword: the prefixes ST, C, N, 4 and n, then OFF or SKEL; CGAL
    // reads at most 41 characters of it.
    constexpr int kMaxKeyword = 41;
    std::string keyword(1, c);
    while (int(keyword.size()) < kMaxKeyword && in.get(c) && is_alnum(c))
        keyword += c;
    std::string_view k = keyword;
    if (k.starts_with("ST")) k.remove_prefix(2);
    if (k.starts_with('C')) k.remove_prefix(1);
    if (k.starts_with('N')) k.remove_prefix(1);
    if (k.starts_with('4')) k.remove_prefix(1);
    const bool n_dimensional = k.starts_with('n');
    if (n_dimensional) k.remove_prefix(1);
    if (k != "OFF" && k != "SKEL")
        malformed("keyword '" + keyword + "' is neither OFF nor SKEL");
    const bool off = k == "OFF";

    OffHeader h;
    // Then the first count (text) or the word BINARY, after comments.
    while ((in >> c) && c == '#') skip_line();
    if (!in) malformed("no counts");
    std::vector<std::int64_t> counts;
    const std::size_t wanted = (n_dimensional ? 1u : 0u) + (off ? 3u : 2u);
    if (is_digit(c)) {
        in.putback(c);
        for (std::size_t i = 0; i < wanted; ++i) {
            std::int64_t n = 0;
            if (!(in >> n)) malformed("a count is not an integer");
            counts.push_back(n);
        }
    } else {
        std::string word(1, c);
        while (int(word.size()) < kMaxKeyword && in.get(c) && is_alnum(c))
            word += c;
        if (word != "BINARY")
            malformed("'" + word + "' where the counts or BINARY belong");
        if (c != '\n') skip_line();
        h.binary = true;
        for (std::size_t i = 0; i < wanted; ++i) {
            std::array<unsigned char, 4> b{};
            if (!in.read(reinterpret_cast<char*>(b.data()), 4))
                malformed("binary counts cut short");
            // Big-endian int32.
            const std::uint32_t u = std::uint32_t(b[0]) << 24 |
                                    std::uint32_t(b[1]) << 16 |
                                    std::uint32_t(b[2]) << 8 | b[3];
            counts.push_back(std::int64_t(std::int32_t(u)));
        }
    }
    // nOFF and nSKEL give the dimension first; SKEL has no edge count.
    std::size_t i = n_dimensional ? 1 : 0;
    h.vertices = counts[i++];
    h.faces = counts[i++];
    h.edges = off ? counts[i] : 0;
    const std::int64_t int_max = std::numeric_limits<int>::max();
    for (const auto& [what, n] : {std::pair{"vertex", h.vertices},
                                  std::pair{"face", h.faces},
                                  std::pair{"edge", h.edges}}) {
        if (n < 0)
            unreadable(path, std::string("OFF header has a negative ") +
                                 what + " count (" + std::to_string(n) + ")");
        if (n > int_max)
            unreadable(path, std::string("OFF header's ") + what +
                                 " count " + std::to_string(n) +
                                 " is beyond int range");
    }
    // CGAL doubles the edge count in an int; the count is not otherwise
    // used, but a file that states it must state one that fits.
    if (h.edges > int_max / 2 || h.vertices + h.faces > kMaxOffElements)
        unreadable(path, "OFF header claims " + std::to_string(h.vertices) +
                             " vertices, " + std::to_string(h.faces) +
                             " faces and " + std::to_string(h.edges) +
                             " edges, beyond what the reader supports");
    const std::streamoff end = in.tellg();
    h.end = end < 0 ? file_size : std::uint64_t(end);
    const std::uint64_t left = file_size - std::min<std::uint64_t>(h.end, file_size);
    // A vertex takes at least 12 bytes in binary (three floats) and two
    // characters in ascii; a face at least 4 bytes (its corner count) or
    // two characters.
    const std::uint64_t vmin = h.binary ? 12 : 2;
    const std::uint64_t fmin = h.binary ? 4 : 2;
    const auto nv = std::uint64_t(h.vertices);
    const auto nf = std::uint64_t(h.faces);
    if (nv > left / vmin || nf > (left - nv * vmin) / fmin)
        unreadable(path, "OFF header claims " + std::to_string(nv) +
                             " vertices and " + std::to_string(nf) +
                             " faces, more than the " + std::to_string(left) +
                             " bytes after it can hold");
    return h;
}

bool read_off(const std::filesystem::path& path, std::uintmax_t file_size,
              std::vector<Point>& points, Polygons& polygons) {
    const OffHeader header = check_off_header(path, file_size);
    std::ifstream is(path, std::ios::binary);
    CGAL::File_scanner_OFF scanner(is);
    if (is.fail()) return false;
    const std::uint64_t nv = scanner.size_of_vertices();
    const std::uint64_t nf = scanner.size_of_facets();
    // The counts checked above must be the ones CGAL read.
    if (scanner.binary() != header.binary ||
        nv != std::uint64_t(header.vertices) ||
        nf != std::uint64_t(header.faces))
        unreadable(path, "malformed OFF header (its counts read two ways)");
    points.resize(nv);
    polygons.resize(nf);
    for (std::size_t i = 0; i < nv; ++i) {
        double x = 0, y = 0, z = 0, w = 0;
        scanner.scan_vertex(x, y, z, w);
        if (w == 0) unreadable(path, "an OFF vertex has homogeneous weight 0");
        points[i] = Point(x / w, y / w, z / w);
        // An ascii vertex line is read whole by scan_vertex; CGAL's
        // scan_normal, scan_color and scan_texture then index that line's
        // numbers without checking how many there are (a COFF vertex line
        // with fewer than three numbers made scan_color read past them), so
        // they are called for binary files only, where they read the stream.
        // The soup keeps positions only.
        if (!scanner.binary()) {
            if (!is.good()) return false;
            continue;
        }
        if (scanner.has_normals()) {
            double nx, ny, nz;
            scanner.scan_normal(nx, ny, nz);
        }
        if (scanner.has_vcolors()) {
            unsigned char r = 0, g = 0, b = 0;
            scanner.scan_color(r, g, b);
        }
        if (scanner.has_textures()) {
            double u, v;
            scanner.scan_texture(u, v);
        }
        if (!is.good()) return false;
    }
    const std::size_t offset = scanner.index_offset();
    std::string line;
    std::vector<double> entries;
    for (std::size_t i = 0; i < nf; ++i) {
        if (scanner.binary()) {
            std::size_t no = std::size_t(-1);
            scanner.scan_facet(no, i);
            if ((!is.eof() && !is.good()) || no > file_size / 4) return false;
            polygons[i].resize(no);
            for (std::size_t j = 0; j < no; ++j) {
                std::size_t id = 0;
                scanner.scan_facet_vertex_index(id, j + 1, i);
                if (!is) return false;
                polygons[i][j] = id;
            }
            // A binary face ends with its number of colour components (0
            // to 4) and those components; CGAL's read_OFF does not skip
            // them, so every face after the first would be misread.
            scanner.skip_to_next_facet(i);
            if (!is) return false;
            continue;
        }
        // As CGAL's File_scanner_OFF::scan_facet: one face per line, after
        // blank and comment lines, every number read as a double.
        while (is >> std::ws && is.peek() == '#') std::getline(is, line);
        if (!std::getline(is, line)) return false;
        line = line.substr(0, line.find('#'));
        std::istringstream numbers(line);
        entries.clear();
        for (double d; numbers >> CGAL::IO::iformat(d);) entries.push_back(d);
        const auto whole = [](double d, double hi) {
            return d >= 0 && d < hi && d == std::floor(d);
        };
        if (entries.empty() || !whole(entries[0], double(entries.size())))
            unreadable(path, "OFF face " + std::to_string(i) +
                                 " does not start with its corner count");
        const std::size_t no = std::size_t(entries[0]);
        polygons[i].resize(no);
        for (std::size_t j = 0; j < no; ++j) {
            const double v = entries[j + 1];
            if (!whole(v, double(nv + offset)) || std::size_t(v) < offset)
                throw InvalidInput("mesh '" + path.string() + "': OFF face " +
                                   std::to_string(i) +
                                   " has a vertex index out of range");
            polygons[i][j] = std::size_t(v) - offset;
        }
    }
    return !is.fail();
}

}  // namespace

PolygonSoupResult read_polygon_soup(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".ply" && ext != ".obj" && ext != ".off" && ext != ".stl")
        throw UsageError("cannot read mesh '" + path.string() +
                         "': unknown extension (expected .ply .obj .off .stl)");
    std::error_code ec;
    const std::filesystem::file_status st = std::filesystem::status(path, ec);
    if (!std::filesystem::exists(st))
        unreadable(path, "no such file");
    // Checked before opening: a FIFO would block the open.
    if (!std::filesystem::is_regular_file(st))
        unreadable(path, "not a regular file");
    const std::uintmax_t file_size = std::filesystem::file_size(path, ec);
    if (ec) unreadable(path, ec.message());

    // 1. Parse with CGAL's soup readers (no merging, no repair), after the
    //    checks above on the counts CGAL trusts.
    std::vector<Point> points;
    Polygons polygons;
    const std::string name = path.string();
    bool ok = false;
    if (ext == ".ply") {
        check_ply(path, file_size);
        ok = CGAL::IO::read_PLY(name, points, polygons);
    } else if (ext == ".obj") {
        ok = CGAL::IO::read_OBJ(name, points, polygons);
    } else if (ext == ".off") {
        ok = read_off(path, file_size, points, polygons);
    } else {
        ok = CGAL::IO::read_STL(name, points, polygons);
    }
    if (!ok)
        unreadable(path, "not a readable " + ext.substr(1) + " file (" +
                             (ext == ".obj"
                                  ? "a malformed line, or a face index out "
                                    "of range"
                                  : "truncated or malformed") +
                             ")");
    if (points.size() >= std::numeric_limits<std::uint32_t>::max())
        throw InvalidInput("mesh '" + path.string() + "' has too many vertices");

    // 2. Copy into an IndexedMesh: triangles, quads, fans for larger faces.
    PolygonSoupResult r;
    r.mesh.points_world.reserve(points.size());
    for (const Point& p : points) r.mesh.points_world.emplace_back(p.x(), p.y(), p.z());
    for (const auto& f : polygons) {
        for (std::size_t v : f)
            if (v >= points.size())
                throw InvalidInput(
                    "mesh '" + path.string() +
                    "': a face references vertex " +
                    // OBJ's negative (relative) indices that reach before
                    // the first vertex arrive here wrapped around.
                    (v > std::size_t(std::numeric_limits<std::int64_t>::max())
                         ? std::string("before the first")
                         : std::to_string(v)) +
                    " of " + std::to_string(points.size()) +
                    " (index out of range)");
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
