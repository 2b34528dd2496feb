#include "engine/io/read_volume.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <initializer_list>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <gtest/gtest.h>
#include <teem/nrrd.h>

namespace isoray {
namespace {

namespace fs = std::filesystem;
using namespace std::string_literals;

// ------------------------------------------------------------ helpers

//! A fresh directory per test, removed afterwards. The name carries the
//! process id and the test name, so parallel ctest runs never share one.
class TempDirTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info =
            ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name =
            std::string(info->test_suite_name()) + "_" + info->name();
        for (char& c : name)
            if (c == '/') c = '_';
        dir_ =
            fs::temp_directory_path() /
            ("isoray_read_volume_" + std::to_string(::getpid()) + "_" + name);
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
    }
    fs::path file(std::string_view name) const { return dir_ / name; }

    fs::path dir_;
};

void write_file(const fs::path& p, std::string_view bytes) {
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    ASSERT_TRUE(out.good()) << p;
}

std::string_view as_chars(std::span<const std::byte> b) {
    return {reinterpret_cast<const char*>(b.data()), b.size()};
}

//! Distinct, byte-asymmetric samples that include the extremes of `T`, so
//! a missing or wrong byte swap changes them.
template <class T>
std::vector<T> test_samples(std::size_t n) {
    std::vector<T> v(n);
    for (std::size_t i = 0; i < n; ++i) {
        if constexpr (std::is_floating_point_v<T>)
            v[i] = T(i) * T(0.37) - T(5);
        else
            v[i] =
                static_cast<T>((std::uint64_t(i) * 0x9E3779B97F4A7C15u) >> 24);
    }
    v[0] = std::numeric_limits<T>::lowest();
    v[1] = std::numeric_limits<T>::max();
    return v;
}

VolumeGeometry test_geometry() {
    VolumeGeometry g;
    g.dims = {3, 4, 5};
    // Binary fractions survive Teem's decimal header text exactly.
    g.spacing_world = {0.5, 2.0, 3.25};
    g.origin_world = {-1.0, 2.5, 7.0};
    return g;
}

template <class T>
Volume make_volume(const VolumeGeometry& g) {
    Volume v(g, dtype_of<T>());
    const std::vector<T> s = test_samples<T>(v.samples<T>().size());
    std::copy(s.begin(), s.end(), v.samples<T>().begin());
    return v;
}

//! The samples of `v` in the requested byte order.
std::string encode(const Volume& v, bool big_endian) {
    std::string bytes(as_chars(v.bytes()));
    const std::size_t size = dtype_size(v.dtype());
    if (big_endian != (std::endian::native == std::endian::big))
        for (std::size_t b = 0; b < bytes.size(); b += size)
            std::reverse(bytes.begin() + std::ptrdiff_t(b),
                         bytes.begin() + std::ptrdiff_t(b + size));
    return bytes;
}

void expect_same_volume(const Volume& actual, const Volume& expected) {
    EXPECT_EQ(actual.dtype(), expected.dtype());
    EXPECT_EQ(actual.geometry().dims, expected.geometry().dims);
    for (int a = 0; a < 3; ++a) {
        EXPECT_DOUBLE_EQ(actual.geometry().spacing_world[a],
                         expected.geometry().spacing_world[a])
            << "axis " << a;
        EXPECT_DOUBLE_EQ(actual.geometry().origin_world[a],
                         expected.geometry().origin_world[a])
            << "axis " << a;
    }
    EXPECT_TRUE(std::ranges::equal(actual.bytes(), expected.bytes()))
        << "samples differ";
}

//! Runs `f`, expects it to throw `E`, and checks that what() contains
//! every one of `parts`.
template <class E, class F>
void expect_error(F&& f, std::initializer_list<std::string_view> parts) {
    try {
        f();
        ADD_FAILURE() << "no exception thrown";
    } catch (const E& e) {
        const std::string what = e.what();
        for (std::string_view part : parts)
            EXPECT_NE(what.find(part), std::string::npos)
                << "message \"" << what << "\" lacks \"" << part << "\"";
    } catch (const std::exception& e) {
        ADD_FAILURE() << "wrong exception type, message: " << e.what();
    }
}

// ------------------------------------------------------------ Teem writing

int nrrd_type_of(DType t) {
    switch (t) {
        case DType::UInt8: return nrrdTypeUChar;
        case DType::Int8: return nrrdTypeChar;
        case DType::UInt16: return nrrdTypeUShort;
        case DType::Int16: return nrrdTypeShort;
        case DType::UInt32: return nrrdTypeUInt;
        case DType::Int32: return nrrdTypeInt;
        case DType::Float32: return nrrdTypeFloat;
        case DType::Float64: return nrrdTypeDouble;
    }
    return nrrdTypeUnknown;
}

struct NrrdWriteParams {
    const NrrdEncoding* encoding = nrrdEncodingRaw;
    //! "spacings" instead of space directions and a space origin
    bool use_spacings = false;
    std::string comment{};  //!< one header comment line, if not empty
};

//! Writes `v` with Teem: attached for a `.nrrd` name, detached (header plus
//! data file next to it) for `.nhdr`.
void save_with_teem(const fs::path& p, const Volume& v,
                    const NrrdWriteParams& params) {
    // nrrdNix, not nrrdNuke: the samples belong to `v`.
    const std::unique_ptr<Nrrd, decltype(&nrrdNix)> nrrd(nrrdNew(), &nrrdNix);
    const std::unique_ptr<NrrdIoState, decltype(&nrrdIoStateNix)> nio(
        nrrdIoStateNew(), &nrrdIoStateNix);
    const VolumeGeometry& g = v.geometry();
    const std::array<std::size_t, 3> sizes = {std::size_t(g.dims.x()),
                                              std::size_t(g.dims.y()),
                                              std::size_t(g.dims.z())};
    ASSERT_EQ(nrrdWrap_nva(nrrd.get(), const_cast<std::byte*>(v.bytes().data()),
                           nrrd_type_of(v.dtype()), 3, sizes.data()),
              0);
    if (params.use_spacings) {
        const std::array<double, 3> sp = {
            g.spacing_world.x(), g.spacing_world.y(), g.spacing_world.z()};
        nrrdAxisInfoSet_nva(nrrd.get(), nrrdAxisInfoSpacing, sp.data());
    } else {
        ASSERT_EQ(nrrdSpaceDimensionSet(nrrd.get(), 3), 0);
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b)
                nrrd->axis[a].spaceDirection[b] =
                    a == b ? g.spacing_world[a] : 0.0;
        ASSERT_EQ(nrrdSpaceOriginSet(nrrd.get(), g.origin_world.data()), 0);
    }
    if (!params.comment.empty()) {
        ASSERT_EQ(nrrdCommentAdd(nrrd.get(), params.comment.c_str()), 0);
    }
    nio->encoding = params.encoding;
    if (nrrdSave(p.c_str(), nrrd.get(), nio.get())) {
        char* err = biffGetDone(NRRD);
        ADD_FAILURE() << "nrrdSave failed: " << err;
        std::free(err);
    }
}

//! An attached NRRD0004 file: header fields, a blank line, then `data`.
std::string attached_nrrd(std::string_view fields, std::string_view data) {
    return "NRRD0004\n" + std::string(fields) + "\n" + std::string(data);
}

const std::string kEightBytesForHuge = "12345678";

using SampleTypes =
    ::testing::Types<std::uint8_t, std::int8_t, std::uint16_t, std::int16_t,
                     std::uint32_t, std::int32_t, float, double>;

// ------------------------------------------------------------ raw

template <class T>
class ReadRawTyped : public TempDirTest {};
TYPED_TEST_SUITE(ReadRawTyped, SampleTypes);

TYPED_TEST(ReadRawTyped, RoundTripPreservesValuesAndGeometryInBothByteOrders) {
    const Volume expected = make_volume<TypeParam>(test_geometry());
    for (const bool big_endian : {false, true}) {
        SCOPED_TRACE(big_endian ? "big endian" : "little endian");
        const fs::path p = this->file("volume.raw");
        write_file(p, encode(expected, big_endian));
        const Volume actual = read_raw(p, {.geometry = test_geometry(),
                                           .dtype = dtype_of<TypeParam>(),
                                           .big_endian = big_endian});
        expect_same_volume(actual, expected);
    }
}

class ReadRaw : public TempDirTest {};

TEST_F(ReadRaw, MissingFileIsIoErrorNamingThePath) {
    const fs::path p = file("absent.raw");
    expect_error<IoError>(
        [&] {
            read_raw(p, {.geometry = test_geometry(), .dtype = DType::UInt8});
        },
        {p.string(), "no such file"});
}

TEST_F(ReadRaw, DirectoryIsIoError) {
    expect_error<IoError>(
        [&] {
            read_raw(dir_,
                     {.geometry = test_geometry(), .dtype = DType::UInt8});
        },
        {dir_.string(), "not a regular file"});
}

TEST_F(ReadRaw, ShorterFileIsTruncated) {
    // 3 x 4 x 5 uint16 samples need 120 bytes.
    const fs::path p = file("short.raw");
    write_file(p, std::string(119, '\0'));
    expect_error<InvalidInput>(
        [&] {
            read_raw(p, {.geometry = test_geometry(), .dtype = DType::UInt16});
        },
        {p.string(), "holds 119 bytes", "dims 3x4x5 of uint16 need 120 bytes",
         "(truncated)"});
}

TEST_F(ReadRaw, LongerFileHasTrailingBytes) {
    const fs::path p = file("long.raw");
    write_file(p, std::string(122, '\0'));
    expect_error<InvalidInput>(
        [&] {
            read_raw(p, {.geometry = test_geometry(), .dtype = DType::UInt16});
        },
        {p.string(), "holds 122 bytes", "need 120 bytes", "2 trailing bytes"});
}

TEST_F(ReadRaw, ZeroOrNegativeDimsAreRejected) {
    const fs::path p = file("empty.raw");
    write_file(p, "");
    for (const Eigen::Vector3i& dims :
         {Eigen::Vector3i(0, 4, 5), Eigen::Vector3i(3, -4, 5)}) {
        VolumeGeometry g = test_geometry();
        g.dims = dims;
        expect_error<InvalidInput>(
            [&] { read_raw(p, {.geometry = g, .dtype = DType::UInt8}); },
            {"dims must be positive"});
    }
}

TEST_F(ReadRaw, DimsWhoseProductOverflowsFailBeforeAnyAllocation) {
    // (2^31 − 1)^3 ≈ 2^93 samples overflows 64 bits; the check must happen
    // before the file is even looked at (under ASan an attempted allocation
    // of that size would abort the test).
    const fs::path p = file("tiny.raw");
    write_file(p, "x");
    VolumeGeometry g = test_geometry();
    const int big = std::numeric_limits<int>::max();
    g.dims = {big, big, big};
    expect_error<InvalidInput>(
        [&] { read_raw(p, {.geometry = g, .dtype = DType::Float64}); },
        {"exceed the limit"});
}

TEST(ParseDtype, UnknownNameIsInvalidInput) {
    expect_error<InvalidInput>([] { parse_dtype("uint7"); },
                               {"unknown dtype 'uint7'"});
}

// ------------------------------------------------------------ NRRD written by
// Teem

template <class T>
class ReadNrrdTyped : public TempDirTest {};
TYPED_TEST_SUITE(ReadNrrdTyped, SampleTypes);

TYPED_TEST(ReadNrrdTyped, TeemWrittenFilesReadBackIdentically) {
    const Volume expected = make_volume<TypeParam>(test_geometry());
    struct Layout {
        std::string_view name;
        const NrrdEncoding* encoding;
    };
    for (const Layout& layout :
         {Layout{"attached_raw.nrrd", nrrdEncodingRaw},
          Layout{"attached_gzip.nrrd", nrrdEncodingGzip},
          Layout{"detached_raw.nhdr", nrrdEncodingRaw},
          Layout{"detached_gzip.nhdr", nrrdEncodingGzip}}) {
        SCOPED_TRACE(layout.name);
        const fs::path p = this->file(layout.name);
        save_with_teem(p, expected, {.encoding = layout.encoding});
        expect_same_volume(read_nrrd(p), expected);
    }
}

class ReadNrrd : public TempDirTest {};

TEST_F(ReadNrrd, DetachedGzipWritesADataFileNextToTheHeader) {
    const Volume expected = make_volume<float>(test_geometry());
    const fs::path p = file("volume.nhdr");
    save_with_teem(p, expected, {.encoding = nrrdEncodingGzip});
    EXPECT_TRUE(fs::exists(file("volume.raw.gz")));
    expect_same_volume(read_nrrd(p), expected);
}

TEST_F(ReadNrrd, SpacingsFieldGivesSpacingAndZeroOrigin) {
    Volume expected = make_volume<std::int16_t>(test_geometry());
    const fs::path p = file("spacings.nrrd");
    save_with_teem(p, expected, {.use_spacings = true});
    expected.geometry().origin_world = Eigen::Vector3d::Zero();
    expect_same_volume(read_nrrd(p), expected);
}

TEST_F(ReadNrrd, BigEndianDataAreConvertedToNativeOrder) {
    const fs::path p = file("big.nrrd");
    write_file(p, attached_nrrd("type: uint16\ndimension: 3\nsizes: 2 1 1\n"
                                "endian: big\nencoding: raw\n",
                                std::string_view("\x01\x02\xA0\x0B", 4)));
    const Volume v = read_nrrd(p);
    ASSERT_EQ(v.dtype(), DType::UInt16);
    EXPECT_EQ(v.view().value(0, 0, 0), 0x0102);
    EXPECT_EQ(v.view().value(1, 0, 0), 0xA00B);
}

TEST_F(ReadNrrd, AsciiEncodingIsDecoded) {
    const fs::path p = file("ascii.nrrd");
    write_file(p, attached_nrrd("type: int8\ndimension: 3\nsizes: 2 2 1\n"
                                "encoding: ascii\n",
                                "-3 7\n127 -128\n"));
    const Volume v = read_nrrd(p);
    EXPECT_EQ(v.view().value(0, 0, 0), -3);
    EXPECT_EQ(v.view().value(1, 0, 0), 7);
    EXPECT_EQ(v.view().value(0, 1, 0), 127);
    EXPECT_EQ(v.view().value(1, 1, 0), -128);
}

TEST_F(ReadNrrd, MissingFileIsIoErrorNamingThePath) {
    const fs::path p = file("absent.nrrd");
    expect_error<IoError>([&] { read_nrrd(p); }, {p.string(), "no such file"});
}

TEST_F(ReadNrrd, MissingDetachedDataFileIsIoErrorNamingIt) {
    const fs::path p = file("lonely.nhdr");
    write_file(p,
               "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
               "encoding: raw\ndata file: lonely.raw\n");
    expect_error<IoError>([&] { read_nrrd(p); },
                          {"lonely.raw", p.string(), "no such file"});
}

TEST_F(ReadNrrd, DetachedDataFileThatIsADirectoryIsIoError) {
    const fs::path p = file("dir.nhdr");
    fs::create_directory(file("dir.raw"));
    write_file(p,
               "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
               "encoding: raw\ndata file: dir.raw\n");
    expect_error<IoError>([&] { read_nrrd(p); },
                          {"dir.raw", p.string(), "not a regular file"});
}

// Opening a FIFO blocks until a writer appears; the type is checked first,
// so this returns (a regression would hang the test until ctest's timeout).
TEST_F(ReadNrrd, DetachedDataFileThatIsAFifoIsIoErrorWithoutBlocking) {
    const fs::path p = file("fifo.nhdr");
    ASSERT_EQ(::mkfifo(file("fifo.raw").c_str(), 0600), 0);
    write_file(p,
               "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
               "encoding: raw\ndata file: fifo.raw\n");
    expect_error<IoError>([&] { read_nrrd(p); },
                          {"fifo.raw", "not a regular file"});
}

TEST_F(ReadNrrd, HeaderThatIsAFifoIsIoErrorWithoutBlocking) {
    ASSERT_EQ(::mkfifo(file("pipe.nrrd").c_str(), 0600), 0);
    expect_error<IoError>([&] { read_nrrd(file("pipe.nrrd")); },
                          {"pipe.nrrd", "not a regular file"});
}

TEST_F(ReadNrrd, SeveralDataFilesOrStandardInputAreUnsupported) {
    write_file(file("a.raw"), "1234");
    write_file(file("b.raw"), "5678");
    struct Case {
        std::string field;
        std::string says;
    };
    for (const Case& c : {Case{"data file: LIST\na.raw\nb.raw\n", "LIST"},
                          Case{"data file: LIST 2\na.raw\nb.raw\n", "LIST"},
                          Case{"data file: %c.raw 97 98 1 2\n", "pattern"},
                          Case{"data file: -\n", "standard input"}}) {
        SCOPED_TRACE(c.field);
        const fs::path p = file("multi.nhdr");
        write_file(p, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
                      "encoding: raw\n" + c.field);
        expect_error<InvalidInput>([&] { read_nrrd(p); },
                                   {p.string(), "unsupported", c.says});
    }
}

// Sizes within kMaxSamples but far beyond the data: refused from the header
// and the data file's size, before Teem allocates 64 GB (under ASan, or
// with little memory, the allocation itself would fail or abort).
TEST_F(ReadNrrd, HugeSizesOverATinyDataFileFailBeforeAllocating) {
    const std::string fields =
        "type: uint8\ndimension: 3\nsizes: 4000 4000 4000\n";
    const fs::path attached = file("huge.nrrd");
    write_file(attached, attached_nrrd(fields + "encoding: raw\n", kEightBytesForHuge));
    expect_error<InvalidInput>([&] { read_nrrd(attached); },
                               {attached.string(), "holds only", "truncated"});

    const fs::path detached = file("huge.nhdr");
    write_file(file("huge.raw.gz"), std::string(100, 'x'));
    write_file(detached, "NRRD0004\n" + fields +
                             "encoding: gzip\ndata file: huge.raw.gz\n");
    expect_error<InvalidInput>(
        [&] { read_nrrd(detached); },
        {detached.string(), "gzip encoding", "huge.raw.gz", "holds only 100"});
}

TEST_F(ReadNrrd, CorruptGzipDataAreInvalidInput) {
    const Volume v = make_volume<float>(test_geometry());
    const fs::path p = file("corrupt.nhdr");
    save_with_teem(p, v, {.encoding = nrrdEncodingGzip});
    const fs::path data = file("corrupt.raw.gz");
    std::string bytes;
    {
        std::ifstream in(data, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    ASSERT_GT(bytes.size(), 40u);
    // Past the 10-byte gzip header: the deflate stream itself.
    for (std::size_t i = 12; i < bytes.size() - 8; i += 3) bytes[i] = char(~bytes[i]);
    write_file(data, bytes);
    expect_error<InvalidInput>([&] { read_nrrd(p); }, {p.string()});
}

// The header lines checked before Teem reads them: comments, key/value
// pairs and "\r\n" or "\r" line ends are all NRRD, and must still be read.
TEST_F(ReadNrrd, CommentsKeyValuePairsAndAnyLineEndsAreRead) {
    for (const std::string eol : {"\n", "\r\n", "\r"}) {
        SCOPED_TRACE(eol == "\n" ? "LF" : eol == "\r\n" ? "CRLF" : "CR");
        const fs::path p = file("ok.nrrd");
        write_file(p, "NRRD0004" + eol + "# a comment" + eol + "type: uint8" +
                          eol + "dimension: 3" + eol + "sizes: 2 2 2" + eol +
                          "made by:=hand: with a colon" + eol +
                          "encoding: raw" + eol + eol + kEightBytesForHuge);
        Volume v = read_nrrd(p);
        EXPECT_EQ(v.geometry().dims, Eigen::Vector3i(2, 2, 2));
        EXPECT_EQ(v.samples<std::uint8_t>()[7], std::uint8_t('8'));
    }
}

// Teem's gzip reader passes data without the gzip magic through as raw
// bytes, so eight raw bytes declared gzip were read as the samples.
TEST_F(ReadNrrd, GzipDataWithoutTheGzipMagicAreInvalidInput) {
    const std::string fields =
        "type: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n";
    const fs::path attached = file("plain.nrrd");
    write_file(attached, attached_nrrd(fields, kEightBytesForHuge));
    expect_error<InvalidInput>([&] { read_nrrd(attached); },
                               {attached.string(), "gzip magic bytes 1f 8b"});

    const fs::path detached = file("plain.nhdr");
    write_file(file("plain.raw.gz"), kEightBytesForHuge);
    write_file(detached, "NRRD0004\n" + fields + "data file: plain.raw.gz\n");
    expect_error<InvalidInput>(
        [&] { read_nrrd(detached); },
        {detached.string(), "plain.raw.gz", "gzip magic bytes 1f 8b"});

    // The magic is looked for where Teem starts the gzip stream: past
    // "line skip" lines of the data file.
    const Volume v = make_volume<std::uint16_t>(test_geometry());
    const fs::path teem = file("skip.nhdr");
    save_with_teem(teem, v, {.encoding = nrrdEncodingGzip});
    std::string header, data;
    {
        std::ifstream h(teem, std::ios::binary), d(file("skip.raw.gz"), std::ios::binary);
        header.assign(std::istreambuf_iterator<char>(h), {});
        data.assign(std::istreambuf_iterator<char>(d), {});
    }
    write_file(file("skip.raw.gz"), "a text line first\n" + data);
    write_file(teem, header + "line skip: 1\n");
    expect_same_volume(read_nrrd(teem), v);
}

TEST_F(ReadNrrd, TruncatedDetachedDataFileIsInvalidInput) {
    const fs::path p = file("short.nhdr");
    write_file(p,
               "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\n"
               "encoding: raw\ndata file: short.raw\n");
    write_file(file("short.raw"), "1234567");
    expect_error<InvalidInput>([&] { read_nrrd(p); },
                               {p.string(), "truncated", "holds only 7"});
}

TEST_F(ReadNrrd, TruncatedGzipDataFileIsInvalidInput) {
    const Volume v = make_volume<double>(test_geometry());
    const fs::path p = file("cut.nhdr");
    save_with_teem(p, v, {.encoding = nrrdEncodingGzip});
    const fs::path data = file("cut.raw.gz");
    fs::resize_file(data, fs::file_size(data) / 2);
    expect_error<InvalidInput>([&] { read_nrrd(p); },
                               {p.string(), "truncated", "but received"});
}

//! One malformed or unsupported NRRD file and a piece of the message it
//! must produce.
struct BadNrrd {
    std::string name;
    std::string content;
    std::string message_part;
};

class ReadNrrdBadInput : public TempDirTest,
                         public ::testing::WithParamInterface<BadNrrd> {};

TEST_P(ReadNrrdBadInput, IsInvalidInputNamingTheProblem) {
    const fs::path p = file("bad.nrrd");
    write_file(p, GetParam().content);
    expect_error<InvalidInput>([&] { read_nrrd(p); },
                               {p.string(), GetParam().message_part});
}

const std::string kEightBytes = "12345678";
const std::string kFields =
    "type: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n";

// The absurd-size cases must be rejected from the header alone: under ASan a
// real attempt to allocate 10^15 bytes aborts the whole test binary.
INSTANTIATE_TEST_SUITE_P(
    MalformedOrUnsupported, ReadNrrdBadInput,
    ::testing::Values(
        BadNrrd{"GarbageText", "hello, this is not a volume\n", "NRRD magic"},
        BadNrrd{"PlainNumberTable", "1 2 3\n4 5 6\n", "NRRD magic"},
        BadNrrd{"EmptyFile", "", "NRRD magic"},
        BadNrrd{"UnknownMagicVersion",
                "NRRD0009\n" + kFields + "\n" + kEightBytes, "NRRD0009"},
        // Found by fuzz_read_nrrd: Teem fell back to its other formats and
        // leaked (LeakSanitizer in the sanitizer build).
        BadNrrd{"MagicThatIsNoNrrdVersion",
                "NRRD00St16invalid_argum0004nanJtyping: raw\nspacings2 0.5 1 2\n\n",
                "magic 'NRRD00St' is not NRRD0001 to NRRD0005"},
        BadNrrd{"MagicCutShort", "NRRD00", "magic 'NRRD00'"},
        // Found by fuzz_read_nrrd: Teem compares the whole first line with
        // its magics, so a valid magic followed by more bytes on its line
        // sent it to its other formats, whose plain-text reader took the
        // "nan" for a number and leaked its buffers on the rest.
        BadNrrd{"MagicLineWithMoreThanTheMagic",
                "NRRD0004none\xffnsoi\xff\xff\xff\xff\xff\xff\xff\xff\xff"
                "nan\xff\xff\xff\xff" "000 2\nencoding: ra\n\n",
                "the magic line 'NRRD0004none?nsoi?????????nan????000 2' "
                "holds more than the magic NRRD0004"},
        BadNrrd{"MagicLineWithATrailingSpace", "NRRD0004 \n" + kFields + "\n" + kEightBytes,
                "holds more than the magic NRRD0004"},
        BadNrrd{"HeaderLineWithUnknownFieldName",
                attached_nrrd(kFields + "colour: red\n", kEightBytes),
                "line 6 'colour: red' is neither a comment"},
        BadNrrd{"HeaderLineWithANulByte",
                attached_nrrd("type: uint8\ndim"s + '\0' + "ension: 3\n", kEightBytes),
                "line 3 'dim?ension: 3' holds a NUL byte"},
        BadNrrd{"HeaderLineOfBlanks",
                attached_nrrd(kFields + "  \n", kEightBytes),
                "line 6 '  ' is neither"},
        BadNrrd{"MissingSizes",
                attached_nrrd("type: uint8\ndimension: 3\nencoding: raw\n", ""),
                "required field: sizes"},
        BadNrrd{"LineWithoutField",
                attached_nrrd(kFields + "what is this\n", kEightBytes),
                "what is this"},
        BadNrrd{"UnknownType",
                attached_nrrd(
                    "type: uint7\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n",
                    kEightBytes),
                "uint7"},
        BadNrrd{"DimensionTwo",
                attached_nrrd(
                    "type: uint8\ndimension: 2\nsizes: 2 4\nencoding: raw\n",
                    kEightBytes),
                "dimension 2, need 3"},
        BadNrrd{
            "DimensionFour",
            attached_nrrd(
                "type: uint8\ndimension: 4\nsizes: 2 2 2 1\nencoding: raw\n",
                kEightBytes),
            "dimension 4, need 3"},
        BadNrrd{"BlockType",
                attached_nrrd("type: block\nblock size: 1\nendian: little\n"
                              "dimension: 3\nsizes: 2 2 2\nencoding: raw\n",
                              kEightBytes),
                "type block"},
        BadNrrd{"Int64Type",
                attached_nrrd("type: int64\nendian: little\ndimension: 3\n"
                              "sizes: 1 1 1\nencoding: raw\n",
                              kEightBytes),
                "type long long int"},
        BadNrrd{
            "Bzip2Encoding",
            attached_nrrd(
                "type: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n",
                kEightBytes),
            "encoding bzip2"},
        BadNrrd{"ZrlEncoding",
                attached_nrrd(
                    "type: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: zrl\n",
                    kEightBytes),
                "encoding zrl"},
        BadNrrd{"UnknownEncoding",
                attached_nrrd(
                    "type: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: lz4\n",
                    kEightBytes),
                "lz4"},
        BadNrrd{"RotatedSpaceDirections",
                attached_nrrd(kFields +
                                  "space dimension: 3\n"
                                  "space directions: (0,1,0) (1,0,0) (0,0,1)\n",
                              kEightBytes),
                "space direction of axis 0 is (0,1,0)"},
        BadNrrd{
            "ShearedSpaceDirections",
            attached_nrrd(kFields +
                              "space dimension: 3\n"
                              "space directions: (1,0,0) (0.5,1,0) (0,0,1)\n",
                          kEightBytes),
            "space direction of axis 1 is (0.5,1,0)"},
        BadNrrd{
            "FlippedSpaceDirection",
            attached_nrrd(kFields +
                              "space dimension: 3\n"
                              "space directions: (1,0,0) (0,1,0) (0,0,-2)\n",
                          kEightBytes),
            "space direction of axis 2 is (0,0,-2)"},
        BadNrrd{
            "MissingSpaceDirection",
            attached_nrrd(kFields + "space dimension: 3\n"
                                    "space directions: (1,0,0) none (0,0,1)\n",
                          kEightBytes),
            "axis 1 has no space direction"},
        BadNrrd{"TwoDimensionalSpace",
                attached_nrrd(kFields + "space dimension: 2\n"
                                        "space directions: (1,0) (0,1) (1,1)\n",
                              kEightBytes),
                "space dimension 2, need 3"},
        BadNrrd{"VectorAxis",
                attached_nrrd("type: uint8\ndimension: 3\nsizes: 3 2 2\n"
                              "kinds: 3-vector domain domain\nencoding: raw\n",
                              "123456789012"),
                "axis 0 has kind 3-vector"},
        BadNrrd{"ZeroSpacing",
                attached_nrrd(kFields + "spacings: 0 1 1\n", kEightBytes),
                "spacing"},
        BadNrrd{"NanSpacing",
                attached_nrrd(kFields + "spacings: nan 1 1\n", kEightBytes),
                "spacing of axis 0 is nan"},
        BadNrrd{"InfiniteSpacing",
                attached_nrrd(kFields + "spacings: 1 inf 1\n", kEightBytes),
                "axis 1 spacing (inf) invalid"},
        BadNrrd{"NegativeSpacing",
                attached_nrrd(kFields + "spacings: 1 1 -2\n", kEightBytes),
                "spacing of axis 2 is -2"},
        BadNrrd{"InfiniteSpaceDirection",
                attached_nrrd(kFields +
                                  "space dimension: 3\n"
                                  "space directions: (inf,0,0) (0,1,0) (0,0,1)\n",
                              kEightBytes),
                "space directions"},
        BadNrrd{"ZeroSpaceDirection",
                attached_nrrd(kFields +
                                  "space dimension: 3\n"
                                  "space directions: (1,0,0) (0,0,0) (0,0,1)\n",
                              kEightBytes),
                "space direction of axis 1 is (0,0,0), a zero spacing"},
        BadNrrd{"NanSpaceOrigin",
                attached_nrrd(kFields +
                                  "space dimension: 3\n"
                                  "space directions: (1,0,0) (0,1,0) (0,0,1)\n"
                                  "space origin: (nan,nan,nan)\n",
                              kEightBytes),
                "space origin component 0 is nan"},
        BadNrrd{"InfiniteSpaceOrigin",
                attached_nrrd(kFields +
                                  "space dimension: 3\n"
                                  "space directions: (1,0,0) (0,1,0) (0,0,1)\n"
                                  "space origin: (0,-inf,0)\n",
                              kEightBytes),
                "space origin"},
        BadNrrd{"SizesOverflowingIntProduct",
                attached_nrrd(
                    "type: uint8\ndimension: 3\n"
                    "sizes: 65536 65536 65536\nencoding: raw\n",
                    kEightBytes),
                "exceed the limit"},
        BadNrrd{"ZeroSize",
                attached_nrrd(
                    "type: uint8\ndimension: 3\nsizes: 0 2 2\nencoding: raw\n",
                    kEightBytes),
                "size is zero"},
        BadNrrd{"NegativeSize",
                attached_nrrd(
                    "type: uint8\ndimension: 3\nsizes: -1 2 2\nencoding: raw\n",
                    kEightBytes),
                "sizes"},
        BadNrrd{"AbsurdSizes",
                attached_nrrd(
                    "type: uint8\ndimension: 3\nsizes: 100000 100000 100000\n"
                    "encoding: raw\n",
                    kEightBytes),
                "exceed the limit"},
        BadNrrd{
            "AxisSizeBeyondInt",
            attached_nrrd("type: uint8\ndimension: 3\nsizes: 3000000000 1 1\n"
                          "encoding: raw\n",
                          kEightBytes),
            "axis 0 size 3000000000 exceeds"},
        BadNrrd{"SizesOverflowingSizeT",
                attached_nrrd(
                    "type: uint8\ndimension: 3\n"
                    "sizes: 2147483648 2147483648 2147483648\nencoding: raw\n",
                    kEightBytes),
                "too large"},
        BadNrrd{"TruncatedAttachedData", attached_nrrd(kFields, "1234"),
                "got only 4"}),
    [](const ::testing::TestParamInfo<BadNrrd>& info) {
        return info.param.name;
    });

// ------------------------------------------------------------ real data

//! A volume of the shared data set, with the facts its README lists.
struct SharedVolume {
    std::string name;
    Eigen::Vector3i dims;
    DType dtype;
    Eigen::Vector3d spacing_world;
    Eigen::Vector3d origin_world;
    double isovalue;
};

class ReadSharedData : public ::testing::TestWithParam<SharedVolume> {};

TEST_P(ReadSharedData, NrrdMatchesReadmeAndRawSamples) {
    const fs::path dir = ISORAY_SHARED_DATA_DIR;
    if (!fs::exists(dir)) GTEST_SKIP() << "no shared data at " << dir;
    const SharedVolume& e = GetParam();
    const fs::path header = dir / (e.name + ".nhdr");

    const LoadedVolume loaded = read_volume(header.string());
    const Volume& v = loaded.volume;
    EXPECT_EQ(v.dtype(), e.dtype);
    EXPECT_EQ(v.geometry().dims, e.dims);
    for (int a = 0; a < 3; ++a) {
        EXPECT_DOUBLE_EQ(v.geometry().spacing_world[a], e.spacing_world[a]);
        EXPECT_DOUBLE_EQ(v.geometry().origin_world[a], e.origin_world[a]);
    }
    ASSERT_TRUE(loaded.suggested_isovalue.has_value());
    EXPECT_DOUBLE_EQ(*loaded.suggested_isovalue, e.isovalue);
    EXPECT_EQ(loaded.source, header.string());

    const Volume raw =
        read_raw(dir / (e.name + ".raw"),
                 {.geometry = {e.dims, e.spacing_world, e.origin_world},
                  .dtype = e.dtype});
    EXPECT_TRUE(std::ranges::equal(v.bytes(), raw.bytes())) << "samples differ";
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, ReadSharedData,
    ::testing::Values(
        SharedVolume{"brainsmall",
                     {128, 128, 84},
                     DType::UInt8,
                     {1, 1, 1},
                     {0, 0, 0},
                     30.5},
        SharedVolume{
            "nut", {68, 41, 59}, DType::UInt8, {1, 1, 1}, {0, 0, 0}, 127.5},
        SharedVolume{
            "heart", {32, 32, 12}, DType::UInt8, {1, 1, 4}, {0, 0, 0}, 100.5},
        SharedVolume{"dx_mri",
                     {128, 128, 16},
                     DType::UInt16,
                     {1.77315, 1.77315, 2.06667},
                     {0, 0, 0},
                     10500.5},
        SharedVolume{"water",
                     {40, 60, 20},
                     DType::Float32,
                     {0.1, 0.1, 0.1},
                     {-1, -3, -2},
                     0.05},
        SharedVolume{"imide",
                     {23, 43, 48},
                     DType::Float32,
                     {0.4, 0.4, 0.4},
                     {9.427, 8.383, 4.3},
                     0.25},
        SharedVolume{"em_1c3w",
                     {72, 72, 72},
                     DType::Float32,
                     {1, 1, 1},
                     {0, 0, 0},
                     0.09}),
    [](const ::testing::TestParamInfo<SharedVolume>& info) {
        return info.param.name;
    });

TEST(ReadRepoData, ShippedNutMatchesItsReadme) {
    const fs::path dir = ISORAY_REPO_DATA_DIR;
    const LoadedVolume loaded = read_volume((dir / "nut.nhdr").string());
    const Volume& v = loaded.volume;
    EXPECT_EQ(v.dtype(), DType::UInt8);
    EXPECT_EQ(v.geometry().dims, Eigen::Vector3i(68, 41, 59));
    EXPECT_EQ(v.geometry().spacing_world, Eigen::Vector3d::Ones());
    EXPECT_EQ(v.geometry().origin_world, Eigen::Vector3d::Zero());
    ASSERT_TRUE(loaded.suggested_isovalue.has_value());
    EXPECT_EQ(*loaded.suggested_isovalue, 127.5);
    const ValueRange range = value_range(v.view());
    EXPECT_EQ(range.min, 0.0);
    EXPECT_EQ(range.max, 255.0);

    const Volume raw = read_raw(
        dir / "nut.raw", {.geometry = v.geometry(), .dtype = DType::UInt8});
    EXPECT_TRUE(std::ranges::equal(v.bytes(), raw.bytes())) << "samples differ";
}

// ------------------------------------------------------------ read_volume

class ReadVolume : public TempDirTest {};

TEST_F(ReadVolume, RawSpecUsesDimsDtypeSpacingOriginAndByteOrder) {
    const Volume expected = make_volume<std::int32_t>(test_geometry());
    const fs::path p = file("volume.bin");
    write_file(p, encode(expected, true));
    const VolumeGeometry g = test_geometry();
    const LoadedVolume loaded =
        read_volume(p.string(), {.dims = g.dims,
                                 .dtype = DType::Int32,
                                 .spacing_world = g.spacing_world,
                                 .origin_world = g.origin_world,
                                 .big_endian = true});
    expect_same_volume(loaded.volume, expected);
    EXPECT_FALSE(loaded.suggested_isovalue.has_value());
    EXPECT_EQ(loaded.source, p.string());
}

TEST_F(ReadVolume, RawSpecDefaultsToUnitSpacingAndZeroOrigin) {
    const fs::path p = file("volume.raw");
    write_file(p, std::string(60, '\x07'));
    const LoadedVolume loaded = read_volume(
        p.string(), {.dims = Eigen::Vector3i(3, 4, 5), .dtype = DType::UInt8});
    EXPECT_EQ(loaded.volume.geometry().spacing_world, Eigen::Vector3d::Ones());
    EXPECT_EQ(loaded.volume.geometry().origin_world, Eigen::Vector3d::Zero());
}

TEST_F(ReadVolume, RawWithoutDimsOrDtypeIsUsageError) {
    const fs::path p = file("volume.raw");
    write_file(p, std::string(60, '\0'));
    const std::string spec = p.string();
    expect_error<UsageError>([&] { read_volume(spec); },
                             {"raw input needs --dims and --dtype"});
    expect_error<UsageError>(
        [&] { read_volume(spec, {.dims = Eigen::Vector3i(3, 4, 5)}); },
        {"raw input needs --dims and --dtype"});
    expect_error<UsageError>(
        [&] { read_volume(spec, {.dtype = DType::UInt8}); },
        {"raw input needs --dims and --dtype"});
}

TEST_F(ReadVolume, NanSampleIsInvalidInputNamingItsCoordinates) {
    Volume v(test_geometry(), DType::Float32);
    v.samples<float>()[v.view().index(1, 2, 3)] =
        std::numeric_limits<float>::quiet_NaN();
    const fs::path p = file("nan.raw");
    write_file(p, as_chars(v.bytes()));
    expect_error<InvalidInput>(
        [&] {
            read_volume(p.string(), {.dims = test_geometry().dims,
                                     .dtype = DType::Float32});
        },
        {"(1, 2, 3)", "NaN"});
}

TEST_F(ReadVolume, InfiniteSampleInNrrdIsInvalidInputNamingItsCoordinates) {
    Volume v(test_geometry(), DType::Float64);
    v.samples<double>()[v.view().index(2, 0, 4)] =
        std::numeric_limits<double>::infinity();
    const fs::path p = file("inf.nrrd");
    save_with_teem(p, v, {.encoding = nrrdEncodingGzip});
    expect_error<InvalidInput>([&] { read_volume(p.string()); },
                               {"(2, 0, 4)", "infinite"});
}

TEST_F(ReadVolume, NrrdSuggestedIsovalueComesFromItsComment) {
    const fs::path p = file("iso.nrrd");
    save_with_teem(p, make_volume<float>(test_geometry()),
                   {.comment = "suggested isovalue: -0.125"});
    const LoadedVolume loaded = read_volume(p.string());
    ASSERT_TRUE(loaded.suggested_isovalue.has_value());
    EXPECT_EQ(*loaded.suggested_isovalue, -0.125);
}

TEST_F(ReadVolume, NrrdWithoutIsovalueCommentSuggestsNone) {
    const fs::path p = file("plain.nrrd");
    save_with_teem(p, make_volume<float>(test_geometry()),
                   {.comment = "just a note"});
    EXPECT_FALSE(read_volume(p.string()).suggested_isovalue.has_value());
}

TEST_F(ReadVolume, MalformedIsovalueCommentIsInvalidInput) {
    const fs::path p = file("badiso.nrrd");
    save_with_teem(p, make_volume<float>(test_geometry()),
                   {.comment = "suggested isovalue: about 3"});
    expect_error<InvalidInput>(
        [&] { read_volume(p.string()); },
        {"suggested isovalue: about 3", "finite isovalue"});
}

TEST_F(ReadVolume, NrrdExtensionIsRecognisedInAnyCase) {
    const Volume expected = make_volume<std::uint16_t>(test_geometry());
    const fs::path p = file("VOLUME.NHDR");
    save_with_teem(p, expected, {});
    expect_same_volume(read_volume(p.string()).volume, expected);
}

TEST_F(ReadVolume, SpacingAndOriginFlagsOverrideNrrdHeader) {
    Volume expected = make_volume<std::uint8_t>(test_geometry());
    const fs::path p = file("override.nrrd");
    save_with_teem(p, expected, {});
    expected.geometry().spacing_world = {0.25, 0.25, 4.0};
    expected.geometry().origin_world = {10.0, -20.0, 30.0};
    const LoadedVolume loaded = read_volume(
        p.string(), {.spacing_world = expected.geometry().spacing_world,
                     .origin_world = expected.geometry().origin_world});
    expect_same_volume(loaded.volume, expected);
}

TEST_F(ReadVolume, MatchingDimsAndDtypeFlagsAreAcceptedForNrrd) {
    const Volume expected = make_volume<std::int8_t>(test_geometry());
    const fs::path p = file("match.nrrd");
    save_with_teem(p, expected, {});
    expect_same_volume(read_volume(p.string(), {.dims = test_geometry().dims,
                                                .dtype = DType::Int8})
                           .volume,
                       expected);
}

TEST_F(ReadVolume, DimsOrDtypeFlagConflictingWithNrrdIsUsageError) {
    const fs::path p = file("conflict.nrrd");
    save_with_teem(p, make_volume<std::int8_t>(test_geometry()), {});
    expect_error<UsageError>(
        [&] { read_volume(p.string(), {.dims = Eigen::Vector3i(5, 4, 3)}); },
        {"--dims 5x4x3", "(3x4x5)", p.string()});
    expect_error<UsageError>(
        [&] { read_volume(p.string(), {.dtype = DType::UInt8}); },
        {"--dtype uint8", "(int8)"});
}

TEST_F(ReadVolume, BigEndianFlagWithNrrdIsUsageError) {
    const fs::path p = file("endian.nrrd");
    save_with_teem(p, make_volume<std::int8_t>(test_geometry()), {});
    expect_error<UsageError>(
        [&] { read_volume(p.string(), {.big_endian = true}); },
        {"--big-endian"});
}

// The overrides are the caller's values (the CLI's --spacing/--origin), so
// bad ones are usage errors, whatever the input.
TEST_F(ReadVolume, BadSpacingOrOriginParamsAreUsageErrors) {
    const fs::path p = file("spacing.nrrd");
    save_with_teem(p, make_volume<std::int8_t>(test_geometry()), {});
    const fs::path raw = file("v.raw");
    write_file(raw, std::string(8, '\0'));
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& sp :
         {Eigen::Vector3d(1.0, 0.0, 1.0), Eigen::Vector3d(nan, 1, 1),
          Eigen::Vector3d(1, inf, 1), Eigen::Vector3d(1, 1, -1)}) {
        SCOPED_TRACE(sp.transpose());
        expect_error<UsageError>(
            [&] { read_volume(p.string(), {.spacing_world = sp}); },
            {"--spacing must be three finite positive numbers"});
        expect_error<UsageError>(
            [&] {
                read_volume(raw.string(), {.dims = Eigen::Vector3i(2, 2, 2),
                                           .dtype = DType::UInt8,
                                           .spacing_world = sp});
            },
            {"--spacing"});
    }
    for (const Eigen::Vector3d& o :
         {Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d(0, 0, -inf)}) {
        SCOPED_TRACE(o.transpose());
        expect_error<UsageError>(
            [&] { read_volume(p.string(), {.origin_world = o}); },
            {"--origin must be three finite numbers"});
    }
}

TEST_F(ReadVolume, MissingNrrdFileIsIoError) {
    const fs::path p = file("absent.nhdr");
    expect_error<IoError>([&] { read_volume(p.string()); }, {p.string()});
}

TEST(ReadVolumeGenerator, GeneratorSpecGivesGeneratedVolumeAndDefaultIsovalue) {
    const LoadedVolume loaded = read_volume("gen:sphere:16");
    EXPECT_EQ(loaded.volume.geometry().dims, Eigen::Vector3i(16, 16, 16));
    ASSERT_TRUE(loaded.suggested_isovalue.has_value());
    EXPECT_EQ(*loaded.suggested_isovalue, 0.0);
    EXPECT_EQ(loaded.source, "gen:sphere:16");
}

TEST(ReadVolumeGenerator, LayoutFlagsWithGeneratorSpecAreUsageError) {
    expect_error<UsageError>(
        [] {
            read_volume("gen:sphere:16", {.dims = Eigen::Vector3i(8, 8, 8)});
        },
        {"generator specs"});
    expect_error<UsageError>(
        [] {
            read_volume("gen:sphere:16",
                        {.spacing_world = Eigen::Vector3d::Ones()});
        },
        {"generator specs"});
}

}  // namespace
}  // namespace isoray
