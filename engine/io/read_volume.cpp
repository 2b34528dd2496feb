#include "engine/io/read_volume.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <utility>
#include <vector>

#include <teem/nrrd.h>

#include "engine/volume/generate_volume.h"

#if defined(ISORAY_LSAN_TEEM_HOOK)
// Teem 1.12's gzip reader returns on a read error (data ending early, a
// stream that is not deflate) without closing the gzFile it opened or
// freeing the clean-up list ("mop") it made, so its zlib state and that
// list stay allocated, out of isoray's reach (see read_nrrd's note).
// Sanitizer builds of isoray (ISORAY_SANITIZE, the fuzz build) tell
// LeakSanitizer so here, for every program that links the reader: the
// tests, the CLI, the fuzz targets. Suppressed: allocations made inside
// Teem's gzip opener and zlib, and Teem's dynamic arrays (a mop is one); a
// Nrrd or NrrdIoState isoray failed to free would still be reported, by the
// allocation in nrrdNew or nrrdIoStateNew. Weak, so a program's own hook
// wins.
extern "C" __attribute__((weak)) const char* __lsan_default_suppressions() {
    return "leak:_nrrdGzOpen\nleak:inflateInit2_\nleak:libz.so\n"
           "leak:airArrayNew\n";
}
#endif

namespace isoray {

namespace {

namespace fs = std::filesystem;

// Appends rather than `"'" + p.string()`, which trips GCC 12's false
// -Wrestrict positive on a one-character literal.
std::string quoted(const fs::path& p) {
    std::string s(1, '\'');
    s += p.string();
    s += '\'';
    return s;
}

std::string format_dims(const Eigen::Vector3i& d) {
    std::ostringstream s;
    s << d.x() << "x" << d.y() << "x" << d.z();
    return s.str();
}

//! \throw IoError unless `p` names an existing regular file.
void require_regular_file(const fs::path& p) {
    std::error_code ec;
    const fs::file_status st = fs::status(p, ec);
    if (!fs::exists(st))
        throw IoError("cannot open " + quoted(p) + ": no such file");
    if (!fs::is_regular_file(st))
        throw IoError("cannot read " + quoted(p) + ": not a regular file");
}

std::ifstream open_binary(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    if (!in)
        throw IoError("cannot open " + quoted(p) + ": " + std::strerror(errno));
    return in;
}

void swap_sample_bytes(std::span<std::byte> bytes, std::size_t sample_size) {
    for (std::size_t b = 0; b + sample_size <= bytes.size(); b += sample_size)
        std::reverse(bytes.begin() + std::ptrdiff_t(b),
                     bytes.begin() + std::ptrdiff_t(b + sample_size));
}

// ---------------------------------------------------------------- Teem

struct NrrdDeleter {
    void operator()(Nrrd* n) const { nrrdNuke(n); }
};
struct NrrdIoDeleter {
    void operator()(NrrdIoState* s) const { nrrdIoStateNix(s); }
};
using NrrdPtr = std::unique_ptr<Nrrd, NrrdDeleter>;
using NrrdIoPtr = std::unique_ptr<NrrdIoState, NrrdIoDeleter>;

// Teem reports errors through biff, one global store keyed by library:
// every Teem call and the error retrieval after it must not interleave with
// another thread's.
std::mutex& teem_mutex() {
    static std::mutex m;
    return m;
}

//! Takes (and clears) Teem's pending NRRD error. Teem stacks one line per
//! call level, "[nrrd] function: message"; the first line only repeats the
//! file name, and the function names mean nothing to a user, so what is
//! returned is the remaining messages joined by "; ", innermost last.
std::string take_teem_error() {
    char* raw = biffGetDone(NRRD);
    const std::string text = raw ? raw : "";
    std::free(raw);

    std::vector<std::string> parts;
    std::istringstream lines(text);
    std::string line;
    bool first = true;
    while (std::getline(lines, line)) {
        if (std::exchange(first, false)) continue;
        constexpr std::string_view kPrefix = "[nrrd] ";
        if (line.starts_with(kPrefix)) line.erase(0, kPrefix.size());
        const std::size_t colon = line.find(':');
        if (colon != std::string::npos &&
            std::all_of(
                line.begin(), line.begin() + std::ptrdiff_t(colon),
                [](unsigned char c) { return std::isalnum(c) || c == '_'; }))
            line.erase(0, colon + 1);
        const std::size_t start = line.find_first_not_of(' ');
        line = start == std::string::npos ? "" : line.substr(start);
        if (!line.empty() && line != "trouble" &&
            line != "trouble reading NRRD file")
            parts.push_back(line);
    }
    if (parts.empty()) return "Teem gave no reason";
    std::string joined = parts.front();
    for (std::size_t i = 1; i < parts.size(); ++i) joined += "; " + parts[i];
    return joined;
}

std::optional<DType> dtype_of_nrrd_type(int type) {
    switch (type) {
        case nrrdTypeUChar: return DType::UInt8;
        case nrrdTypeChar: return DType::Int8;
        case nrrdTypeUShort: return DType::UInt16;
        case nrrdTypeShort: return DType::Int16;
        case nrrdTypeUInt: return DType::UInt32;
        case nrrdTypeInt: return DType::Int32;
        case nrrdTypeFloat: return DType::Float32;
        case nrrdTypeDouble: return DType::Float64;
        default: return std::nullopt;
    }
}

struct NrrdLayout {
    VolumeGeometry geometry;
    DType dtype = DType::UInt8;
};

//! What will read the samples: Teem, decoding them all (any encoding
//! isoray takes), or region reads of byte ranges (raw only).
enum class NrrdReader { Whole, Regions };

[[noreturn]] void unsupported(const fs::path& p, const std::string& what) {
    throw InvalidInput("unsupported NRRD " + quoted(p) + ": " + what);
}

//! Checks that the header describes a volume isoray can hold, in an
//! encoding `reader` takes, and returns its layout. Uses the header fields
//! only, never `nrrd.data`.
NrrdLayout describe_header(const Nrrd& nrrd, const NrrdIoState& nio,
                           const fs::path& p, NrrdReader reader) {
    if (nrrd.dim != 3)
        unsupported(p, "dimension " + std::to_string(nrrd.dim) + ", need 3");

    NrrdLayout layout;
    const std::optional<DType> dtype = dtype_of_nrrd_type(nrrd.type);
    if (!dtype)
        unsupported(p, std::string("type ") + airEnumStr(nrrdType, nrrd.type) +
                           " (need one of uint8, int8, uint16, int16, "
                           "uint32, int32, float32, float64)");
    layout.dtype = *dtype;

    // bzip2 is excluded because Teem 1.12 leaks its decoder state on corrupt
    // bzip2 data; zrl is a Teem extension outside the NRRD format.
    const NrrdEncoding* enc = nio.encoding;
    if (reader == NrrdReader::Regions && enc != nrrdEncodingRaw)
        unsupported(p, std::string("encoding ") + enc->name +
                           "; region reads need raw encoding (samples at "
                           "fixed byte offsets)");
    if (enc != nrrdEncodingRaw && enc != nrrdEncodingGzip &&
        enc != nrrdEncodingAscii && enc != nrrdEncodingHex)
        unsupported(p, std::string("encoding ") + enc->name +
                           " (need raw, gzip, ascii or hex)");

    for (unsigned a = 0; a < 3; ++a) {
        const std::size_t size = nrrd.axis[a].size;
        if (size > std::size_t(std::numeric_limits<int>::max()))
            throw InvalidInput(
                "NRRD " + quoted(p) + ": axis " + std::to_string(a) + " size " +
                std::to_string(size) + " exceeds the largest supported size " +
                std::to_string(std::numeric_limits<int>::max()));
        layout.geometry.dims[a] = int(size);
        const int kind = nrrd.axis[a].kind;
        if (kind != nrrdKindUnknown && !nrrdKindIsDomain(kind))
            unsupported(p, "axis " + std::to_string(a) + " has kind " +
                               airEnumStr(nrrdKind, kind) +
                               ", need a spatial (domain) axis");
    }

    // Teem stores a value the header does not give as NaN, and also parses
    // an explicit "nan" into NaN; `nio.seen` tells the two apart, so a field
    // that is present must hold finite values.
    const auto axis_text = [](unsigned a) { return "axis " + std::to_string(a); };
    if (nrrd.spaceDim > 0) {
        if (nrrd.spaceDim != 3)
            unsupported(p, "space dimension " + std::to_string(nrrd.spaceDim) +
                               ", need 3");
        for (unsigned a = 0; a < 3; ++a) {
            const double* dir = nrrd.axis[a].spaceDirection;
            if (!nrrdSpaceVecExists(3, dir))
                unsupported(p, axis_text(a) + " has no space direction");
            std::ostringstream s;
            s << "space direction of axis " << a << " is (" << dir[0] << ","
              << dir[1] << "," << dir[2] << ")";
            if (!std::isfinite(dir[0]) || !std::isfinite(dir[1]) ||
                !std::isfinite(dir[2]))
                throw InvalidInput("NRRD " + quoted(p) + ": " + s.str() +
                                   ", which is not finite");
            if (dir[0] == 0.0 && dir[1] == 0.0 && dir[2] == 0.0)
                throw InvalidInput("NRRD " + quoted(p) + ": " + s.str() +
                                   ", a zero spacing");
            bool diagonal = dir[a] > 0.0;
            for (unsigned b = 0; b < 3; ++b)
                if (b != a && dir[b] != 0.0) diagonal = false;
            if (!diagonal)
                unsupported(p, s.str() +
                                   "; only axis-aligned directions with a "
                                   "positive diagonal (no rotation, shear or "
                                   "flip) are supported");
            layout.geometry.spacing_world[a] = dir[a];
        }
        for (unsigned a = 0; a < 3; ++a) {
            // A missing "space origin" is NaN in every component.
            const double o = nrrd.spaceOrigin[a];
            if (nio.seen[nrrdField_space_origin] && !std::isfinite(o)) {
                std::ostringstream s;
                s << "NRRD " << quoted(p) << ": space origin component " << a
                  << " is " << o << ", need a finite number";
                throw InvalidInput(s.str());
            }
            layout.geometry.origin_world[a] = std::isnan(o) ? 0.0 : o;
        }
    } else {
        for (unsigned a = 0; a < 3; ++a) {
            const double s = nrrd.axis[a].spacing;
            if (nio.seen[nrrdField_spacings] && !(std::isfinite(s) && s > 0.0)) {
                std::ostringstream m;
                m << "NRRD " << quoted(p) << ": spacing of " << axis_text(a)
                  << " is " << s
                  << ", need a finite positive number (zero, negative and "
                     "nan spacings are refused)";
                throw InvalidInput(m.str());
            }
            layout.geometry.spacing_world[a] = std::isnan(s) ? 1.0 : s;
        }
    }

    try {
        checked_sample_count(layout.geometry);
    } catch (const InvalidInput& e) {
        throw InvalidInput("NRRD " + quoted(p) + ": " + e.what());
    }
    return layout;
}

std::string_view trim(std::string_view s) {
    const std::size_t b = s.find_first_not_of(" \t\r");
    if (b == std::string_view::npos) return {};
    return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

//! Printable text for a message: other bytes become '?', and a long line is
//! cut, so a binary line stays readable on one terminal line.
std::string shown_text(std::string_view s) {
    constexpr std::size_t kMax = 60;
    std::string out;
    for (char c : s.substr(0, kMax))
        out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
    if (s.size() > kMax) out += "...";
    return out;
}

//! The NRRD header as Teem's line reader (airOneLine) splits it: a line ends
//! at "\n", "\r" or "\r\n". Lines run from the magic to the empty line that
//! ends an attached header, or to the end of a detached one.
struct NrrdHeaderText {
    std::vector<std::string> lines;  //!< the magic line first
    //! Where the data of an attached header start: just past the empty
    //! line, or the end of the file if there is none.
    std::uint64_t data_offset = 0;
};

//! Reads one line as airOneLine does; false at the end of the file with
//! nothing read. `offset` advances past the line and its terminator.
bool read_teem_line(std::istream& in, std::string& line,
                    std::uint64_t& offset) {
    line.clear();
    bool any = false;
    for (int c; (c = in.get()) != std::char_traits<char>::eof();) {
        any = true;
        ++offset;
        if (c == '\n') return true;
        if (c == '\r') {
            if (in.peek() == '\n') {
                in.get();
                ++offset;
            }
            return true;
        }
        line += char(c);
    }
    return any;
}

//! Reads and checks the header text before Teem sees it.
//!
//! The magic line must be exactly NRRD0001 to NRRD0005: Teem compares the
//! whole line, and on any other first line it tries its other formats (PNM,
//! VTK, plain text), whose readers leak their buffers on a malformed file
//! and load the whole file even for a header-only read.
//!
//! Every later line must be one Teem's NRRD reader can take: a comment
//! ('#' first), "field: value" with a field Teem knows, or "key:=value".
//! Teem refuses any other line itself, but refusing it here keeps every
//! malformed header off its error paths, and the message names the line.
//! A last line without a terminator is checked too: Teem reads it or not
//! depending on its buffer size.
//! \throw InvalidInput naming the first line that is none of these.
NrrdHeaderText checked_header_text(const fs::path& p) {
    std::ifstream in = open_binary(p);
    NrrdHeaderText h;
    std::string line;
    std::uint64_t offset = 0;
    {
        char magic[8] = {};
        in.read(magic, sizeof magic);
        const std::string_view m(magic, std::size_t(in.gcount()));
        if (!m.starts_with("NRRD"))
            throw InvalidInput("malformed NRRD " + quoted(p) +
                               ": it does not start with the NRRD magic "
                               "(NRRD000x)");
        if (m.size() != 8 || !m.starts_with("NRRD000") || m[7] < '1' ||
            m[7] > '5')
            throw InvalidInput("malformed NRRD " + quoted(p) + ": magic '" +
                               shown_text(m) +
                               "' is not NRRD0001 to NRRD0005");
        in.seekg(0);
    }
    read_teem_line(in, line, offset);
    if (line.size() != 8)
        throw InvalidInput("malformed NRRD " + quoted(p) +
                           ": the magic line '" + shown_text(line) +
                           "' holds more than the magic " + line.substr(0, 8));
    h.lines.push_back(line);
    while (read_teem_line(in, line, offset)) {
        if (line.empty()) {
            h.data_offset = offset;
            return h;
        }
        const std::string where = "malformed NRRD header " + quoted(p) +
                                  ": line " +
                                  std::to_string(h.lines.size() + 1) + " '" +
                                  shown_text(line) + "'";
        if (line.find('\0') != std::string::npos)
            throw InvalidInput(where + " holds a NUL byte");
        h.lines.push_back(line);
        if (line.starts_with('#')) continue;
        // As Teem: a known field name before ": ", else a ":=" anywhere.
        const std::size_t colon = line.find(": ");
        const int field =
            colon == std::string::npos
                ? nrrdField_unknown
                : airEnumVal(nrrdField, line.substr(0, colon).c_str());
        // After "data file: LIST" every line names a data file; such a
        // header is refused as unsupported (checked_data_file).
        if (field == nrrdField_data_file) {
            const std::string_view v = trim(std::string_view(line).substr(colon + 2));
            if (v.substr(0, v.find_first_of(" \t")) == "LIST") return h;
        }
        if (field != nrrdField_unknown) continue;
        if (line.find(":=") != std::string::npos) continue;
        throw InvalidInput(
            where +
            " is neither a comment ('#'), a 'field: value' line with a "
            "NRRD field name nor a 'key:=value' line");
    }
    h.data_offset = offset;
    return h;
}

//! The detached data file a NRRD header names, if any, found before Teem
//! reads the header: Teem opens the data file even for a header-only read,
//! and opening a FIFO (or a device) blocks until something writes to it, so
//! its type must be checked first. Only the "data file" field is looked at;
//! Teem parses everything else (and this field again). A relative name is
//! relative to the header's directory, as for Teem.
//! \throw InvalidInput for a list of data files (`LIST`) or a file-name
//!        pattern (several data files), which isoray does not support, and
//!        for "-" (standard input).
//! \throw IoError if the named file is missing or not a regular file.
std::optional<fs::path> checked_data_file(const fs::path& header,
                                          const NrrdHeaderText& text) {
    for (std::size_t i = 1; i < text.lines.size(); ++i) {
        const std::string& line = text.lines[i];
        if (line.starts_with('#')) continue;
        const std::size_t colon = line.find(": ");
        if (colon == std::string::npos) continue;  // a key/value pair
        const std::string id(line, 0, colon);
        if (airEnumVal(nrrdField, id.c_str()) != nrrdField_data_file) continue;
        const std::string_view value = trim(std::string_view(line).substr(colon + 2));
        std::istringstream words{std::string(value)};
        std::vector<std::string> w;
        for (std::string t; words >> t;) w.push_back(t);
        if (!w.empty() && w[0] == "LIST")
            unsupported(header,
                        "'data file: LIST' (a list of data files); give one "
                        "data file");
        // Teem's pattern form: "data file: NAME%d MIN MAX STEP [SUBDIM]".
        if (w.size() >= 4 && value.find('%') != std::string_view::npos)
            unsupported(header, "'data file: " + std::string(value) +
                                    "' (a pattern naming several data "
                                    "files); give one data file");
        if (value == "-")
            unsupported(header, "'data file: -' (standard input)");
        fs::path f{std::string(value)};
        if (f.is_relative()) f = header.parent_path() / f;
        std::error_code ec;
        const fs::file_status st = fs::status(f, ec);
        if (!fs::exists(st))
            throw IoError("cannot open data file " + quoted(f) +
                          " named by NRRD header " + quoted(header) +
                          ": no such file");
        if (!fs::is_regular_file(st))
            throw IoError("cannot read data file " + quoted(f) +
                          " named by NRRD header " + quoted(header) +
                          ": not a regular file");
        return f;
    }
    return std::nullopt;
}

//! The fewest encoded bytes that can hold `need` decoded bytes of samples
//! of `sample_size` bytes each, so that a header claiming far more samples
//! than its data file can hold fails before Teem allocates them.
std::uint64_t least_encoded_bytes(const NrrdEncoding* enc, std::uint64_t need,
                                  std::size_t sample_size) {
    // deflate compresses at most 1032:1 (zlib's technical notes: a 258-byte
    // match costs at least 2 bits), so gzip data hold at least need / 1032
    // bytes.
    if (enc == nrrdEncodingGzip) return need / 1032;
    // One digit per sample, and a separator between samples.
    if (enc == nrrdEncodingAscii) return 2 * (need / sample_size) - 1;
    // Two hex digits per byte.
    if (enc == nrrdEncodingHex) return 2 * need;
    return need;  // raw
}

//! Teem's gzip reader, like zlib's, passes data without the gzip magic
//! through as they are, so data declared gzip that are not would be read as
//! raw bytes; they must start with the magic 1f 8b. They begin at `offset`
//! of `data` (past an attached header and the skipped lines).
//! \throw InvalidInput if they do not.
void check_gzip_magic(const fs::path& header, const fs::path& data,
                      std::uint64_t offset) {
    std::ifstream in = open_binary(data);
    in.seekg(std::streamoff(offset));
    std::array<unsigned char, 2> magic{};
    in.read(reinterpret_cast<char*>(magic.data()), magic.size());
    if (in.gcount() == 2 && magic[0] == 0x1f && magic[1] == 0x8b) return;
    throw InvalidInput("NRRD " + quoted(header) + ": the data" +
                       (data == header ? std::string() : " in " + quoted(data)) +
                       " are declared gzip but do not start with the gzip "
                       "magic bytes 1f 8b");
}

struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

//! A NRRD header as Teem reads it, without the samples.
struct NrrdHeader {
    NrrdLayout layout;
    std::vector<std::string> comments;  //!< header comments, without "# "
    const NrrdEncoding* encoding = nullptr;
    std::optional<fs::path> data_file;  //!< a detached data file, if any
    fs::path data;  //!< the file holding the data: `data_file` or the header
    //! Bytes of `data` before the lines Teem skips end: the attached
    //! header and the `line skip` lines.
    std::uint64_t lines_end = 0;
    //! Where Teem starts decoding: `lines_end`, then for raw, ascii and
    //! hex data past `byte skip` bytes, or for a negative byte skip at the
    //! samples' size before the end. Bytes of `data`.
    std::uint64_t data_start = 0;
    long byte_skip = 0;  //!< as the header says (default 0)
    bool big_endian = false;  //!< byte order of raw multi-byte samples
};

//! Teem's only report of a data file that ends within the lines or bytes
//! to skip before the samples (or, for a negative byte skip, that is
//! shorter than the samples) is the message of nrrdLineSkip ("hit EOF
//! skipping line") or nrrdByteSkip ("failed to fseek").
bool ends_before_the_data(const std::string& teem_error) {
    return teem_error.find("hit EOF skipping") != std::string::npos ||
           teem_error.find("failed to fseek") != std::string::npos;
}

//! Reads and checks the header of the NRRD `p`, in an encoding `reader`
//! takes, and finds where its data start, without reading the samples.
//! \throw as `read_nrrd`, except for the checks on the data themselves.
NrrdHeader read_nrrd_header(const fs::path& p, NrrdReader reader) {
    require_regular_file(p);
    const NrrdHeaderText text = checked_header_text(p);
    NrrdHeader h;
    h.data_file = checked_data_file(p, text);
    h.data = h.data_file.value_or(p);

    const std::lock_guard lock(teem_mutex());
    // Header only: Teem allocates nothing for the samples, but it opens the
    // data and skips what its header says to skip before them; keeping
    // that file open tells where they start.
    const NrrdPtr header(nrrdNew());
    const NrrdIoPtr nio(nrrdIoStateNew());
    nio->skipData = 1;
    nio->keepNrrdDataFileOpen = 1;
    if (nrrdLoad(header.get(), p.string().c_str(), nio.get())) {
        const std::string why = take_teem_error();
        if (ends_before_the_data(why))
            throw InvalidInput(
                "NRRD " + quoted(p) + ": " +
                (h.data_file ? "the data file " + quoted(h.data) : "the file") +
                " ends before the samples its header describes (truncated): " +
                why);
        throw InvalidInput("malformed NRRD header " + quoted(p) + ": " + why);
    }
    const FilePtr data(std::exchange(nio->dataFile, nullptr));
    h.layout = describe_header(*header, *nio, p, reader);
    if (!data)
        throw IoError("cannot read the data of NRRD " + quoted(p) +
                      ": Teem kept no data file open");
    h.encoding = nio->encoding;
    h.byte_skip = nio->byteSkip;
    h.big_endian = nio->endian == airEndianBig;
    for (unsigned i = 0; i < header->cmtArr->len; ++i)
        h.comments.emplace_back(header->cmt[i]);

    // Teem does not keep where the skipped lines end: they are skipped
    // again, by Teem, from where they start.
    const long start = std::ftell(data.get());
    const long lines_from = h.data_file ? 0 : long(text.data_offset);
    if (start < 0 || std::fseek(data.get(), lines_from, SEEK_SET) != 0)
        throw IoError("cannot read " + quoted(h.data) + ": " +
                      std::strerror(errno));
    if (nrrdLineSkip(data.get(), nio.get()))
        throw InvalidInput("NRRD " + quoted(p) + ": cannot skip the lines " +
                           "before the data (truncated): " + take_teem_error());
    const long lines_end = std::ftell(data.get());
    if (lines_end < 0)
        throw IoError("cannot read " + quoted(h.data) + ": " +
                      std::strerror(errno));
    h.lines_end = std::uint64_t(lines_end);
    h.data_start = std::uint64_t(start);
    return h;
}

//! The samples must fit in the bytes there are: a bound for every
//! encoding, from the data file's size (Teem checks the exact size once it
//! reads them).
//! \throw InvalidInput ("truncated") if they do not.
void check_encoded_size(const NrrdHeader& h, const fs::path& p) {
    std::error_code ec;
    std::uint64_t have = fs::file_size(h.data, ec);
    if (ec) throw IoError("cannot read " + quoted(h.data) + ": " + ec.message());
    const std::size_t size = dtype_size(h.layout.dtype);
    const std::uint64_t need = checked_sample_count(h.layout.geometry) * size;
    std::uint64_t least = least_encoded_bytes(h.encoding, need, size);
    // Teem skips byteSkip bytes of the file before raw, ascii or hex data,
    // but of the decompressed stream for gzip.
    const std::uint64_t skip = h.byte_skip > 0 ? std::uint64_t(h.byte_skip) : 0;
    if (h.encoding == nrrdEncodingGzip)
        least = least_encoded_bytes(h.encoding, need + skip, size);
    else if (h.data_file)
        have -= std::min(have, skip);
    if (have < least) {
        std::ostringstream s;
        s << "NRRD " << quoted(p) << ": sizes "
          << format_dims(h.layout.geometry.dims) << " of "
          << dtype_name(h.layout.dtype) << " need " << need
          << " bytes of samples, which take at least " << least
          << " bytes in " << h.encoding->name << " encoding, but "
          << (h.data_file ? "the data file " + quoted(h.data) : "the file")
          << " holds only " << have << " (truncated)";
        throw InvalidInput(s.str());
    }
}

//! Raw samples, read by byte range, must lie where Teem finds them: in the
//! file, past the header and the skipped lines (exact where
//! check_encoded_size is a bound).
//! \throw InvalidInput ("truncated") if they do not.
void check_raw_extent(const NrrdHeader& h, const fs::path& p) {
    std::error_code ec;
    const std::uint64_t size = fs::file_size(h.data, ec);
    if (ec) throw IoError("cannot read " + quoted(h.data) + ": " + ec.message());
    const std::uint64_t need =
        checked_sample_count(h.layout.geometry) * dtype_size(h.layout.dtype);
    const std::uint64_t from = h.byte_skip < 0 ? h.lines_end : h.data_start;
    const std::uint64_t have = size - std::min(size, from);
    if (h.data_start >= h.lines_end && h.data_start <= size &&
        size - h.data_start >= need)
        return;
    const std::string file =
        h.data_file ? "the data file " + quoted(h.data) : "the file";
    const std::string skipped = h.data_file
                                    ? "the skipped lines"
                                    : "the header and the skipped lines";
    std::ostringstream s;
    s << "NRRD " << quoted(p) << ": sizes "
      << format_dims(h.layout.geometry.dims) << " of "
      << dtype_name(h.layout.dtype) << " need " << need << " bytes of samples ";
    if (h.byte_skip < 0)
        s << "at the end of " << file << " (byte skip " << h.byte_skip
          << "), but it holds only " << have << " past " << skipped;
    else
        s << "from byte " << from << " of " << file << " (past " << skipped
          << " and " << h.byte_skip << " skipped bytes), but it holds only "
          << have << " from there";
    s << " (truncated)";
    throw InvalidInput(s.str());
}

struct NrrdContents {
    Volume volume;
    std::vector<std::string> comments;  //!< header comments, without "# "
};

NrrdContents load_nrrd(const fs::path& p) {
    // 1. The header, and a bound on the data from it.
    const NrrdHeader header = read_nrrd_header(p, NrrdReader::Whole);
    check_encoded_size(header, p);
    if (header.encoding == nrrdEncodingGzip)
        check_gzip_magic(p, header.data, header.lines_end);

    // 2. The samples, now that their size is known to be sane. The layout
    //    is taken again from this read so that it describes the samples
    //    Teem loaded even if the file changed in between.
    const std::lock_guard lock(teem_mutex());
    const NrrdPtr nrrd(nrrdNew());
    const NrrdIoPtr nio(nrrdIoStateNew());
    if (nrrdLoad(nrrd.get(), p.string().c_str(), nio.get()))
        throw InvalidInput(
            "cannot read the samples of NRRD " + quoted(p) +
            " (truncated or corrupt data?): " + take_teem_error());
    const NrrdLayout layout = describe_header(*nrrd, *nio, p, NrrdReader::Whole);

    // 3. Copy into an owning volume of the same type.
    NrrdContents out{Volume(layout.geometry, layout.dtype), {}};
    const std::span<std::byte> dst = out.volume.bytes();
    std::memcpy(dst.data(), nrrd->data, dst.size());
    for (unsigned i = 0; i < nrrd->cmtArr->len; ++i)
        out.comments.emplace_back(nrrd->cmt[i]);
    return out;
}

//! The value of a "suggested isovalue: V" comment, if there is one.
//! \throw InvalidInput if such a comment does not hold a finite number.
std::optional<double> suggested_isovalue(
    const std::vector<std::string>& comments, const fs::path& p) {
    constexpr std::string_view kKey = "suggested isovalue:";
    for (const std::string& c : comments) {
        std::string_view s = c;
        s.remove_prefix(std::min(s.find_first_not_of(" \t"), s.size()));
        if (!s.starts_with(kKey)) continue;
        s.remove_prefix(kKey.size());
        s.remove_prefix(std::min(s.find_first_not_of(" \t"), s.size()));
        s = s.substr(0, s.find_last_not_of(" \t\r") + 1);
        double v = 0.0;
        const auto [end, ec] =
            std::from_chars(s.data(), s.data() + s.size(), v);
        if (ec != std::errc{} || end != s.data() + s.size() || s.empty() ||
            !std::isfinite(v))
            throw InvalidInput("NRRD " + quoted(p) + ": comment '" + c +
                               "' does not hold a finite isovalue");
        return v;
    }
    return std::nullopt;
}

bool has_nrrd_extension(std::string_view spec) {
    std::string ext = fs::path(spec).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".nrrd" || ext == ".nhdr";
}

LoadedVolume read_generated(std::string_view spec, const ReadParams& params) {
    if (params.dims || params.dtype || params.spacing_world ||
        params.origin_world || params.big_endian)
        throw UsageError(
            "--dims, --dtype, --spacing, --origin and --big-endian do not "
            "apply to generator specs ('" +
            std::string(spec) + "'); give the size in the spec");
    GeneratedVolume g = generate_volume(spec);
    return {std::move(g.volume), g.default_isovalue, std::string(spec)};
}

//! Checked before any input is opened: a bad value here is the caller's
//! (the command line's), not the data's.
//! \throw UsageError for a spacing that is not finite and > 0 or an origin
//!        that is not finite.
void check_overrides(const ReadParams& params) {
    for (int a = 0; a < 3; ++a) {
        if (params.spacing_world &&
            !(std::isfinite((*params.spacing_world)[a]) &&
              (*params.spacing_world)[a] > 0.0)) {
            std::ostringstream s;
            s << "--spacing must be three finite positive numbers, got "
              << params.spacing_world->transpose();
            throw UsageError(s.str());
        }
        if (params.origin_world && !std::isfinite((*params.origin_world)[a])) {
            std::ostringstream s;
            s << "--origin must be three finite numbers, got "
              << params.origin_world->transpose();
            throw UsageError(s.str());
        }
    }
}

//! \throw UsageError if `params` sets the byte order of the NRRD `p`.
void check_nrrd_byte_order(const ReadParams& params, const fs::path& p) {
    if (params.big_endian)
        throw UsageError("--big-endian applies to raw input only; " +
                         quoted(p) + " is NRRD, whose header gives the order");
}

//! Applies the overrides of `params` to the geometry `g` of the NRRD `p`,
//! whose header gives `g` and `dtype`.
//! \throw UsageError if dims or dtype are given and disagree with the
//!        header.
void apply_nrrd_overrides(VolumeGeometry& g, DType dtype,
                          const ReadParams& params, const fs::path& p) {
    if (params.dims && *params.dims != g.dims)
        throw UsageError("--dims " + format_dims(*params.dims) +
                         " disagree with the NRRD header of " + quoted(p) +
                         " (" + format_dims(g.dims) + ")");
    if (params.dtype && *params.dtype != dtype)
        throw UsageError("--dtype " + std::string(dtype_name(*params.dtype)) +
                         " disagrees with the NRRD header of " + quoted(p) +
                         " (" + std::string(dtype_name(dtype)) + ")");
    if (params.spacing_world) g.spacing_world = *params.spacing_world;
    if (params.origin_world) g.origin_world = *params.origin_world;
    checked_sample_count(g);
}

LoadedVolume read_nrrd_spec(std::string_view spec, const ReadParams& params) {
    const fs::path p(spec);
    check_nrrd_byte_order(params, p);
    NrrdContents c = load_nrrd(p);
    apply_nrrd_overrides(c.volume.geometry(), c.volume.dtype(), params, p);
    return {std::move(c.volume), suggested_isovalue(c.comments, p),
            std::string(spec)};
}

//! The layout `params` give a raw file.
//! \throw UsageError if they lack dims or dtype.
RawParams raw_params(std::string_view spec, const ReadParams& params) {
    if (!params.dims || !params.dtype)
        throw UsageError("raw input needs --dims and --dtype ('" +
                         std::string(spec) +
                         "' is neither a gen: spec nor a .nrrd/.nhdr file)");
    RawParams raw;
    raw.geometry.dims = *params.dims;
    raw.geometry.spacing_world =
        params.spacing_world.value_or(Eigen::Vector3d::Ones());
    raw.geometry.origin_world =
        params.origin_world.value_or(Eigen::Vector3d::Zero());
    raw.dtype = *params.dtype;
    raw.big_endian = params.big_endian;
    return raw;
}

LoadedVolume read_raw_spec(std::string_view spec, const ReadParams& params) {
    return {read_raw(fs::path(spec), raw_params(spec, params)), std::nullopt,
            std::string(spec)};
}

//! Checks that the raw file `path` holds exactly the samples `params`
//! describe.
//! \throw as `read_raw`, except for a file that cannot be read.
void check_raw_file(const fs::path& path, const RawParams& params) {
    const std::uint64_t need =
        checked_sample_count(params.geometry) * dtype_size(params.dtype);
    require_regular_file(path);
    std::error_code ec;
    const std::uintmax_t have = fs::file_size(path, ec);
    if (ec) throw IoError("cannot read " + quoted(path) + ": " + ec.message());
    if (have != need) {
        std::ostringstream s;
        s << "file " << quoted(path) << " holds " << have << " bytes but dims "
          << format_dims(params.geometry.dims) << " of "
          << dtype_name(params.dtype) << " need " << need << " bytes ("
          << (have < need ? "truncated"
                          : std::to_string(have - need) + " trailing bytes")
          << ")";
        throw InvalidInput(s.str());
    }
}

}  // namespace

void detail::to_native_order(std::span<std::byte> samples, DType t,
                             bool big_endian) {
    const bool native_big = std::endian::native == std::endian::big;
    if (big_endian != native_big && dtype_size(t) > 1)
        swap_sample_bytes(samples, dtype_size(t));
}

Volume read_raw(const std::filesystem::path& path, const RawParams& params) {
    check_raw_file(path, params);
    std::ifstream in = open_binary(path);
    Volume volume(params.geometry, params.dtype);
    const std::span<std::byte> bytes = volume.bytes();
    in.read(reinterpret_cast<char*>(bytes.data()),
            std::streamsize(bytes.size()));
    if (std::size_t(in.gcount()) != bytes.size())
        throw IoError("cannot read " + quoted(path) + ": got " +
                      std::to_string(in.gcount()) + " of " +
                      std::to_string(bytes.size()) + " bytes");
    detail::to_native_order(bytes, params.dtype, params.big_endian);
    return volume;
}

Volume read_nrrd(const std::filesystem::path& path) {
    return std::move(load_nrrd(path).volume);
}

LoadedVolume read_volume(std::string_view spec, const ReadParams& params) {
    check_overrides(params);
    LoadedVolume loaded;
    if (is_generator_spec(spec))
        loaded = read_generated(spec, params);
    else if (has_nrrd_extension(spec))
        loaded = read_nrrd_spec(spec, params);
    else
        loaded = read_raw_spec(spec, params);
    check_finite(loaded.volume.view());
    return loaded;
}

VolumeFileLayout describe_volume_file(std::string_view spec,
                                      const ReadParams& params) {
    check_overrides(params);
    if (is_generator_spec(spec))
        throw UsageError("'" + std::string(spec) +
                         "' is a generator spec, not a file: only raw and "
                         "NRRD files are read by region");
    const fs::path p(spec);
    if (!has_nrrd_extension(spec)) {
        const RawParams raw = raw_params(spec, params);
        check_raw_file(p, raw);
        return {raw.geometry, raw.dtype, p, 0, raw.big_endian, std::nullopt};
    }
    check_nrrd_byte_order(params, p);
    const NrrdHeader h = read_nrrd_header(p, NrrdReader::Regions);
    check_raw_extent(h, p);
    VolumeFileLayout layout{h.layout.geometry, h.layout.dtype, h.data,
                            h.data_start, h.big_endian, std::nullopt};
    apply_nrrd_overrides(layout.geometry, layout.dtype, params, p);
    layout.suggested_isovalue = suggested_isovalue(h.comments, p);
    return layout;
}

}  // namespace isoray
