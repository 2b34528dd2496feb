// describe_volume_file and FileSource: boxes read from raw and NRRD files
// (every dtype, both byte orders, attached and detached headers, line and
// byte skips, byte skip -1) equal the in-memory reader's (read_volume, then
// VolumeSource) byte for byte, from one thread or several, and cost no byte
// beyond the box; the whole-grid range equals the in-memory volume's and a
// non-finite sample is refused with its position; files that are short,
// long, not raw-encoded, missing or not files, generator specs and boxes
// outside the grid are refused with the right exception and message.

#include "engine/io/file_source.h"

#include <gtest/gtest.h>
#include <teem/nrrd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "engine/exceptions.h"
#include "engine/volume/sample_source.h"
#include "tests/support/temp_dir.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

// ------------------------------------------------------------ inputs

//! Small, with no two sides alike, so that a swapped axis shows.
const Eigen::Vector3i kDims(7, 5, 6);

std::size_t sample_count(const Eigen::Vector3i& dims) {
    return std::size_t(dims.x()) * std::size_t(dims.y()) * std::size_t(dims.z());
}

//! Random: every bit random for integers (the whole range of the type,
//! bytes that differ, so a wrong byte order shows), uniform in ±1000 for
//! floats. Quantised: five levels, so neighbours tie.
enum class Data { Random, Quantised };

template <class T>
std::vector<T> make_samples(std::size_t n, Data data, unsigned seed) {
    std::mt19937 rng(seed);
    std::vector<T> out(n);
    for (T& x : out) {
        const int level = int(rng() % 5);
        if (data == Data::Quantised)
            x = std::is_floating_point_v<T> ? T(level * 0.25 - 0.5) : T(level * 3);
        else if constexpr (std::is_floating_point_v<T>)
            x = std::uniform_real_distribution<T>(T(-1000), T(1000))(rng);
        else {
            const std::uint64_t bits = (std::uint64_t(rng()) << 32) | rng();
            std::memcpy(&x, &bits, sizeof(T));
        }
    }
    return out;
}

//! The samples' bytes as a file in the given byte order holds them.
template <class T>
std::string stored_bytes(const std::vector<T>& samples, bool big_endian) {
    std::string out(samples.size() * sizeof(T), '\0');
    std::memcpy(out.data(), samples.data(), out.size());
    if (big_endian != (std::endian::native == std::endian::big))
        for (std::size_t at = 0; at < out.size(); at += sizeof(T))
            for (std::size_t b = 0; b < sizeof(T) / 2; ++b)
                std::swap(out[at + b], out[at + sizeof(T) - 1 - b]);
    return out;
}

void write_file(const fs::path& p, std::string_view bytes) {
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    f.close();
    ASSERT_TRUE(f) << "cannot write " << p;
}

//! The NRRD name of a dtype (Teem spells the floats "float" and "double").
std::string teem_type(DType t) {
    if (t == DType::Float32) return "float";
    if (t == DType::Float64) return "double";
    return std::string(dtype_name(t));
}

//! The header fields every hand-written NRRD here starts with.
std::string raw_nrrd_fields(DType t, bool big_endian) {
    return "NRRD0004\ntype: " + teem_type(t) + "\ndimension: 3\nsizes: " +
           std::to_string(kDims.x()) + " " + std::to_string(kDims.y()) + " " +
           std::to_string(kDims.z()) + "\nencoding: raw\nendian: " +
           (big_endian ? "big" : "little") + "\nspacings: 0.5 2 1.25\n";
}

//! Where a hand-written NRRD puts its samples: in the header file or a data
//! file next to it, after `before` (what its skip fields skip), followed by
//! `after`.
struct NrrdCase {
    std::string name;
    bool detached = false;
    std::string fields{};  //!< header fields after raw_nrrd_fields
    std::string before{};
    std::string after{};
};

const std::vector<NrrdCase> kNrrdCases = {
    {.name = "attached"},
    {.name = "attached_trailing_bytes", .after = "trailing"},
    {.name = "attached_line_and_byte_skip",
     .fields = "line skip: 2\nbyte skip: 5\n",
     .before = "first line\r\nsecond line\n12345"},
    {.name = "attached_byte_skip_minus_one",
     .fields = "line skip: 1\nbyte skip: -1\n",
     .before = "a line\nand bytes that are not samples"},
    {.name = "detached", .detached = true},
    {.name = "detached_line_and_byte_skip",
     .detached = true,
     .fields = "line skip: 3\nbyte skip: 4\n",
     .before = "l1\nl2\rl3\r\nskip",
     .after = "tail"},
    {.name = "detached_byte_skip_minus_one",
     .detached = true,
     .fields = "byte skip: -1\n",
     .before = "not samples"},
};

struct WrittenNrrd {
    fs::path header;
    fs::path data;  //!< the file holding the samples
};

//! Writes `samples` (stored bytes) as `c` in `dir`.
WrittenNrrd write_nrrd(const fs::path& dir, const NrrdCase& c,
                       const std::string& fields, const std::string& samples) {
    const std::string payload = c.before + samples + c.after;
    if (!c.detached) {
        const fs::path p = dir / (c.name + ".nrrd");
        write_file(p, fields + c.fields + "\n" + payload);
        return {p, p};
    }
    const WrittenNrrd w{dir / (c.name + ".nhdr"), dir / (c.name + ".raw")};
    write_file(w.data, payload);
    write_file(w.header, fields + c.fields + "data file: " + c.name + ".raw\n");
    return w;
}

//! Writes `v` through Teem in `encoding`: attached for a `.nrrd` name,
//! detached for `.nhdr`.
void save_with_teem(const fs::path& p, const Volume& v, const NrrdEncoding* encoding) {
    // nrrdNix frees the Nrrd but not the samples it wraps, which are v's.
    const std::unique_ptr<Nrrd, decltype(&nrrdNix)> wrapped(nrrdNew(), &nrrdNix);
    const std::unique_ptr<NrrdIoState, decltype(&nrrdIoStateNix)> io(nrrdIoStateNew(),
                                                                     &nrrdIoStateNix);
    const Eigen::Vector3i& d = v.geometry().dims;
    const std::array<std::size_t, 3> sizes{std::size_t(d.x()), std::size_t(d.y()),
                                           std::size_t(d.z())};
    const int type = airEnumVal(nrrdType, teem_type(v.dtype()).c_str());
    io->encoding = encoding;
    if (nrrdWrap_nva(wrapped.get(), const_cast<std::byte*>(v.bytes().data()), type, 3,
                     sizes.data()) != 0 ||
        nrrdSave(p.c_str(), wrapped.get(), io.get()) != 0) {
        char* why = biffGetDone(NRRD);
        ADD_FAILURE() << "Teem cannot write " << p << ": " << why;
        std::free(why);
    }
}

template <class T>
Volume volume_of(const std::vector<T>& samples, const Eigen::Vector3i& dims) {
    Volume v({.dims = dims}, dtype_of<T>());
    std::copy(samples.begin(), samples.end(), v.samples<T>().begin());
    return v;
}

// ------------------------------------------------------------ boxes

//! The whole grid; its eight corner samples; whole rows of a few slices and
//! whole slices (read as one run per slice, or one run); random boxes, most
//! stretched to touch one face of the grid (each face in turn); random
//! single samples.
std::vector<SampleBox> test_boxes(const Eigen::Vector3i& n, unsigned seed) {
    std::vector<SampleBox> boxes{{Eigen::Vector3i::Zero(), n}};
    for (int c = 0; c < 8; ++c)
        boxes.push_back({{c & 1 ? n.x() - 1 : 0, c & 2 ? n.y() - 1 : 0,
                          c & 4 ? n.z() - 1 : 0},
                         Eigen::Vector3i::Ones()});
    boxes.push_back({{0, 1, 2}, {n.x(), n.y() - 2, 3}});
    boxes.push_back({{0, 0, 1}, {n.x(), n.y(), n.z() - 2}});
    std::mt19937 rng(seed);
    const auto uniform = [&](int lo, int hi) {
        return std::uniform_int_distribution<int>(lo, hi)(rng);
    };
    for (int i = 0; i < 42; ++i) {
        SampleBox b;
        for (int a = 0; a < 3; ++a) {
            b.lo[a] = uniform(0, n[a] - 1);
            b.dims[a] = uniform(1, n[a] - b.lo[a]);
        }
        const int face = i % 7;  // 0 to 5: a face, 6: none
        const int a = face / 2;
        if (face < 6 && face % 2 == 0) {
            b.dims[a] += b.lo[a];
            b.lo[a] = 0;
        } else if (face < 6) {
            b.dims[a] = n[a] - b.lo[a];
        }
        boxes.push_back(b);
    }
    for (int i = 0; i < 8; ++i)
        boxes.push_back({{uniform(0, n.x() - 1), uniform(0, n.y() - 1),
                          uniform(0, n.z() - 1)},
                         Eigen::Vector3i::Ones()});
    return boxes;
}

std::vector<std::byte> read_bytes(const SampleSource& s, const SampleBox& box) {
    std::vector<std::byte> out(box.count() * dtype_size(s.dtype()));
    s.read(box, out);
    return out;
}

std::string describe(const SampleBox& b) {
    std::ostringstream s;
    s << "box at (" << b.lo.transpose() << ") of (" << b.dims.transpose() << ")";
    return s.str();
}

//! Every box read from `file` equals the same box read from `memory`, and
//! the whole-grid ranges are equal.
void expect_same_as_memory(const FileSource& file, const Volume& memory, unsigned seed) {
    const VolumeSource oracle(memory.view());
    for (const SampleBox& box : test_boxes(memory.geometry().dims, seed)) {
        const Volume want = read_box(oracle, box);
        EXPECT_TRUE(std::ranges::equal(read_bytes(file, box), want.bytes()))
            << describe(box);
    }
    const ValueRange want = value_range(memory.view());
    const ValueRange got = file.value_range();
    EXPECT_EQ(got.min, want.min);
    EXPECT_EQ(got.max, want.max);
}

void expect_same_geometry(const VolumeGeometry& got, const VolumeGeometry& want) {
    EXPECT_EQ(got.dims, want.dims);
    EXPECT_EQ(got.spacing_world, want.spacing_world);
    EXPECT_EQ(got.origin_world, want.origin_world);
}

// ------------------------------------------------------------ errors

//! The message of the `E` that `f` throws (a test failure if it throws
//! nothing or another type).
template <class E, class F>
std::string message_of(F&& f) {
    try {
        f();
    } catch (const E& e) {
        return e.what();
    } catch (const std::exception& e) {
        ADD_FAILURE() << "an exception of another type: " << e.what();
        return {};
    }
    ADD_FAILURE() << "no exception";
    return {};
}

void expect_mentions(const std::string& message,
                     std::initializer_list<std::string_view> parts) {
    for (std::string_view part : parts)
        EXPECT_NE(message.find(part), std::string::npos)
            << "\"" << message << "\" does not mention \"" << part << "\"";
}

using SampleTypes = ::testing::Types<std::uint8_t, std::int8_t, std::uint16_t, std::int16_t,
                                     std::uint32_t, std::int32_t, float, double>;

template <class T>
class FileSourceTyped : public ::testing::Test {
protected:
    TempDir dir_;
};
TYPED_TEST_SUITE(FileSourceTyped, SampleTypes);

// ------------------------------------------------------------ equal reads

TYPED_TEST(FileSourceTyped, RawBoxesAndRangeEqualTheInMemoryReaderInBothByteOrders) {
    using T = TypeParam;
    unsigned seed = 1;
    for (const Data data : {Data::Random, Data::Quantised})
        for (const bool big_endian : {false, true}) {
            SCOPED_TRACE(std::string(data == Data::Random ? "random" : "quantised") +
                         (big_endian ? ", big endian" : ", little endian"));
            const fs::path p = this->dir_.path() / "volume.raw";
            const std::vector<T> samples = make_samples<T>(sample_count(kDims), data, ++seed);
            write_file(p, stored_bytes(samples, big_endian));
            const ReadParams params{.dims = kDims,
                                    .dtype = dtype_of<T>(),
                                    .spacing_world = Eigen::Vector3d(0.5, 1, 2),
                                    .origin_world = Eigen::Vector3d(-1, 0, 3),
                                    .big_endian = big_endian};
            const LoadedVolume memory = read_volume(p.string(), params);
            const VolumeFileLayout layout = describe_volume_file(p.string(), params);
            EXPECT_EQ(layout.data, p);
            EXPECT_EQ(layout.offset, 0u);
            EXPECT_EQ(layout.dtype, dtype_of<T>());
            EXPECT_FALSE(layout.suggested_isovalue);
            expect_same_geometry(layout.geometry, memory.volume.geometry());
            expect_same_as_memory(FileSource(layout), memory.volume, seed);
        }
}

TYPED_TEST(FileSourceTyped, NrrdBoxesAndRangeEqualTheInMemoryReaderForEveryLayout) {
    using T = TypeParam;
    unsigned seed = 100;
    for (const NrrdCase& c : kNrrdCases)
        for (const bool big_endian : {false, true}) {
            SCOPED_TRACE(c.name + (big_endian ? ", big endian" : ", little endian"));
            const Data data = ++seed % 2 ? Data::Random : Data::Quantised;
            const std::string samples =
                stored_bytes(make_samples<T>(sample_count(kDims), data, seed), big_endian);
            const WrittenNrrd w = write_nrrd(this->dir_.path(), c,
                                             raw_nrrd_fields(dtype_of<T>(), big_endian), samples);
            const LoadedVolume memory = read_volume(w.header.string());
            const VolumeFileLayout layout = describe_volume_file(w.header.string());
            EXPECT_EQ(layout.data, w.data);
            EXPECT_EQ(layout.offset, fs::file_size(w.data) - samples.size() - c.after.size());
            EXPECT_EQ(layout.dtype, dtype_of<T>());
            expect_same_geometry(layout.geometry, memory.volume.geometry());
            expect_same_as_memory(FileSource(layout), memory.volume, seed);
        }
}

TYPED_TEST(FileSourceTyped, TeemWrittenRawNrrdBoxesEqualTheInMemoryReader) {
    using T = TypeParam;
    const Volume v = volume_of(make_samples<T>(sample_count(kDims), Data::Random, 7), kDims);
    for (const char* name : {"attached.nrrd", "detached.nhdr"}) {
        SCOPED_TRACE(name);
        const fs::path p = this->dir_.path() / name;
        save_with_teem(p, v, nrrdEncodingRaw);
        const LoadedVolume memory = read_volume(p.string());
        EXPECT_TRUE(std::ranges::equal(memory.volume.bytes(), v.bytes()));
        expect_same_as_memory(FileSource(describe_volume_file(p.string())), memory.volume, 7);
    }
}

// ------------------------------------------------------------ what is read

TEST(FileSource, ReadsTheBytesOfTheBoxAndNoMore) {
    const TempDir dir;
    const fs::path p = dir.path() / "volume.raw";
    write_file(p, stored_bytes(make_samples<std::int16_t>(sample_count(kDims), Data::Random, 3),
                               false));
    const FileSource file(
        describe_volume_file(p.string(), {.dims = kDims, .dtype = DType::Int16}));
    EXPECT_EQ(file.bytes_read(), 0u);
    for (const SampleBox& box : test_boxes(kDims, 3)) {
        const std::uint64_t before = file.bytes_read();
        read_bytes(file, box);
        EXPECT_EQ(file.bytes_read() - before, box.count() * sizeof(std::int16_t))
            << describe(box);
    }
    const std::uint64_t before = file.bytes_read();
    file.read({{2, 1, 0}, {0, 3, 3}}, {});
    EXPECT_EQ(file.bytes_read(), before) << "an empty box reads nothing";
}

TEST(FileSource, RangeOverSeveralScanBuffersEqualsTheInMemoryRangeAndReadsTheFileOnce) {
    // 128 x 128 x 66 float64 samples are more than the 8 MiB value_range
    // reads at a time.
    const Eigen::Vector3i dims(128, 128, 66);
    const TempDir dir;
    const fs::path p = dir.path() / "large.raw";
    std::vector<double> samples = make_samples<double>(sample_count(dims), Data::Random, 9);
    samples.back() = 5000.0;  // the largest sample, in the last buffer
    write_file(p, stored_bytes(samples, true));
    const ReadParams params{.dims = dims, .dtype = DType::Float64, .big_endian = true};
    const FileSource file(describe_volume_file(p.string(), params));
    const ValueRange want = value_range(read_volume(p.string(), params).volume.view());
    const ValueRange got = file.value_range();
    EXPECT_EQ(got.min, want.min);
    EXPECT_EQ(got.max, 5000.0);
    EXPECT_EQ(file.bytes_read(), samples.size() * sizeof(double));
    file.value_range();
    EXPECT_EQ(file.bytes_read(), samples.size() * sizeof(double)) << "found once";

    // A non-finite sample in the second buffer is named by its position.
    const Eigen::Vector3i at(3, 100, 65);
    samples[(std::size_t(at.z()) * 128 + std::size_t(at.y())) * 128 + std::size_t(at.x())] =
        -std::numeric_limits<double>::infinity();
    write_file(p, stored_bytes(samples, true));
    const FileSource changed(describe_volume_file(p.string(), params));
    expect_mentions(message_of<InvalidInput>([&] { changed.value_range(); }),
                    {"sample (3, 100, 65) is infinite", p.string()});
}

TEST(FileSource, NonFiniteSampleIsRefusedByTheRangeNamingItsPositionAndTheFile) {
    const TempDir dir;
    for (const bool nan : {true, false}) {
        SCOPED_TRACE(nan ? "NaN" : "infinity");
        std::vector<float> samples = make_samples<float>(sample_count(kDims), Data::Quantised, 4);
        const float bad = nan ? std::numeric_limits<float>::quiet_NaN()
                              : std::numeric_limits<float>::infinity();
        samples[(3 * 5 + 2) * 7 + 4] = bad;  // sample (4, 2, 3)
        samples.back() = bad;                // a later one
        const WrittenNrrd w = write_nrrd(dir.path(), kNrrdCases[2],
                                         raw_nrrd_fields(DType::Float32, false),
                                         stored_bytes(samples, false));
        const FileSource file(describe_volume_file(w.header.string()));
        const std::string sample =
            std::string("sample (4, 2, 3) is ") + (nan ? "NaN" : "infinite");
        for (int call = 0; call < 2; ++call)
            expect_mentions(message_of<InvalidInput>([&] { file.value_range(); }),
                            {sample, w.data.string()});
        // read_volume refuses the same sample.
        expect_mentions(message_of<InvalidInput>([&] { read_volume(w.header.string()); }),
                        {sample});
        // Reads do not judge the values: the box holding it is read as stored.
        const std::vector<std::byte> one = read_bytes(file, {{4, 2, 3}, {1, 1, 1}});
        float got = 0;
        std::memcpy(&got, one.data(), sizeof got);
        EXPECT_EQ(std::isnan(got), nan);
    }
}

TEST(FileSource, ConcurrentReadsGiveTheSameBytesAsOneThread) {
    const TempDir dir;
    const std::vector<std::uint16_t> samples =
        make_samples<std::uint16_t>(sample_count(kDims), Data::Random, 11);
    const WrittenNrrd w = write_nrrd(dir.path(), kNrrdCases[5],
                                     raw_nrrd_fields(DType::UInt16, true),
                                     stored_bytes(samples, true));
    const FileSource file(describe_volume_file(w.header.string()));
    const Volume memory = read_volume(w.header.string()).volume;
    const VolumeSource oracle(memory.view());
    const ValueRange want_range = value_range(memory.view());

    constexpr int kThreads = 4;
    std::vector<std::vector<SampleBox>> boxes;
    std::vector<std::vector<std::vector<std::byte>>> got(kThreads);
    std::vector<ValueRange> ranges(kThreads);
    for (int t = 0; t < kThreads; ++t) boxes.push_back(test_boxes(kDims, 20 + unsigned(t)));
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t)
        threads.emplace_back([&, t] {
            for (int round = 0; round < 4; ++round)
                for (const SampleBox& box : boxes[std::size_t(t)])
                    got[std::size_t(t)].push_back(read_bytes(file, box));
            ranges[std::size_t(t)] = file.value_range();
        });
    for (std::thread& t : threads) t.join();

    for (std::size_t t = 0; t < kThreads; ++t) {
        EXPECT_EQ(ranges[t].min, want_range.min);
        EXPECT_EQ(ranges[t].max, want_range.max);
        const std::vector<SampleBox>& b = boxes[t];
        ASSERT_EQ(got[t].size(), 4 * b.size());
        for (std::size_t i = 0; i < got[t].size(); ++i)
            EXPECT_TRUE(std::ranges::equal(got[t][i], read_box(oracle, b[i % b.size()]).bytes()))
                << "thread " << t << ", " << describe(b[i % b.size()]);
    }
}

// ------------------------------------------------------------ refusals

class FileSourceRefuses : public ::testing::Test {
protected:
    fs::path raw_file(std::size_t bytes) const {
        const fs::path p = dir_.path() / "volume.raw";
        write_file(p, std::string(bytes, '\x7f'));
        return p;
    }
    //! 7 x 5 x 6 uint16: 420 bytes.
    const ReadParams uint16_raw_{.dims = kDims, .dtype = DType::UInt16};
    TempDir dir_;
};

TEST_F(FileSourceRefuses, TruncatedOrLongerRawFile) {
    const fs::path short_file = raw_file(419);
    expect_mentions(
        message_of<InvalidInput>([&] { describe_volume_file(short_file.string(), uint16_raw_); }),
        {short_file.string(), "holds 419 bytes", "need 420 bytes", "(truncated)"});
    const fs::path long_file = raw_file(423);
    expect_mentions(
        message_of<InvalidInput>([&] { describe_volume_file(long_file.string(), uint16_raw_); }),
        {long_file.string(), "3 trailing bytes"});
}

TEST_F(FileSourceRefuses, FileThatShrankBeforeItWasOpened) {
    const fs::path p = raw_file(420);
    const VolumeFileLayout layout = describe_volume_file(p.string(), uint16_raw_);
    fs::resize_file(p, 100);
    expect_mentions(message_of<InvalidInput>([&] { FileSource{layout}; }),
                    {p.string(), "holds 100 bytes", "truncated"});
}

TEST_F(FileSourceRefuses, ReadsOfAFileThatShrankAfterItWasOpened) {
    const fs::path p = raw_file(420);
    const FileSource file(describe_volume_file(p.string(), uint16_raw_));
    fs::resize_file(p, 100);
    EXPECT_NO_THROW(read_bytes(file, {{0, 0, 0}, {7, 5, 1}})) << "within what is left";
    expect_mentions(
        message_of<IoError>([&] { read_bytes(file, {Eigen::Vector3i::Zero(), kDims}); }),
        {p.string(), "shrank"});
    expect_mentions(message_of<IoError>([&] { file.value_range(); }), {p.string(), "shrank"});
}

TEST_F(FileSourceRefuses, TruncatedNrrdData) {
    const std::string fields = raw_nrrd_fields(DType::UInt16, false);
    const std::string samples(420, '\x01');
    struct Short {
        NrrdCase file;
        std::string samples;
    };
    for (const Short& s : {
             Short{{.name = "attached_samples_cut"}, samples.substr(0, 419)},
             Short{{.name = "detached_samples_cut", .detached = true}, samples.substr(0, 10)},
             Short{{.name = "attached_lines_missing", .fields = "line skip: 3\n",
                    .before = "one line\n"},
                   ""},
             Short{{.name = "detached_lines_missing", .detached = true,
                    .fields = "line skip: 2\n", .before = "one line\n"},
                   ""},
             Short{{.name = "bytes_to_skip_missing", .fields = "byte skip: 1000\n"}, samples},
             Short{{.name = "detached_bytes_to_skip_missing", .detached = true,
                    .fields = "line skip: 1\nbyte skip: 3\n", .before = "line\nab"},
                   samples.substr(0, 418)},
             // The last 420 bytes of the file would reach into the header.
             Short{{.name = "attached_minus_one_into_the_header",
                    .fields = "byte skip: -1\n"},
                   samples.substr(0, 380)},
             Short{{.name = "attached_minus_one_into_the_lines",
                    .fields = "line skip: 1\nbyte skip: -1\n",
                    .before = "a line that is not samples\n"},
                   samples.substr(0, 410)},
             Short{{.name = "detached_minus_one", .detached = true,
                    .fields = "byte skip: -1\n"},
                   samples.substr(0, 419)},
         }) {
        SCOPED_TRACE(s.file.name);
        const WrittenNrrd w = write_nrrd(dir_.path(), s.file, fields, s.samples);
        expect_mentions(
            message_of<InvalidInput>([&] { describe_volume_file(w.header.string()); }),
            {w.header.string(), "truncated"});
    }
}

TEST_F(FileSourceRefuses, NrrdEncodingsOtherThanRaw) {
    const Volume v = volume_of(make_samples<std::int16_t>(sample_count(kDims), Data::Random, 5),
                               kDims);
    for (const NrrdEncoding* encoding : {nrrdEncodingGzip, nrrdEncodingAscii, nrrdEncodingHex})
        for (const char* extension : {".nrrd", ".nhdr"}) {
            SCOPED_TRACE(std::string(encoding->name) + extension);
            const fs::path p = dir_.path() / (std::string("volume") + extension);
            save_with_teem(p, v, encoding);
            // read_volume takes it: only region reads need raw.
            EXPECT_TRUE(std::ranges::equal(read_volume(p.string()).volume.bytes(), v.bytes()));
            expect_mentions(message_of<InvalidInput>([&] { describe_volume_file(p.string()); }),
                            {p.string(), std::string("encoding ") + encoding->name,
                             "region reads need raw encoding"});
        }
}

TEST_F(FileSourceRefuses, GeneratorSpecs) {
    expect_mentions(message_of<UsageError>([] { describe_volume_file("gen:sphere:16"); }),
                    {"gen:sphere:16", "not a file"});
}

TEST_F(FileSourceRefuses, MissingFiles) {
    const fs::path raw = dir_.path() / "absent.raw";
    expect_mentions(
        message_of<IoError>([&] { describe_volume_file(raw.string(), uint16_raw_); }),
        {raw.string(), "no such file"});
    const fs::path nrrd = dir_.path() / "absent.nhdr";
    expect_mentions(message_of<IoError>([&] { describe_volume_file(nrrd.string()); }),
                    {nrrd.string(), "no such file"});
    write_file(nrrd, raw_nrrd_fields(DType::UInt8, false) + "data file: gone.raw\n");
    expect_mentions(message_of<IoError>([&] { describe_volume_file(nrrd.string()); }),
                    {"gone.raw", "no such file"});
    VolumeFileLayout layout{.geometry = {.dims = kDims}, .data = raw};
    expect_mentions(message_of<IoError>([&] { FileSource{layout}; }),
                    {raw.string(), "cannot open"});
}

TEST_F(FileSourceRefuses, Directories) {
    const fs::path sub = dir_.path() / "sub.raw";
    fs::create_directory(sub);
    expect_mentions(
        message_of<IoError>([&] { describe_volume_file(sub.string(), uint16_raw_); }),
        {sub.string(), "not a regular file"});
    VolumeFileLayout layout{.geometry = {.dims = kDims}, .data = sub};
    expect_mentions(message_of<IoError>([&] { FileSource{layout}; }),
                    {sub.string(), "not a regular file"});
}

TEST_F(FileSourceRefuses, BoxesOutsideTheGridOrBuffersOfTheWrongSize) {
    const FileSource file(describe_volume_file(raw_file(420).string(), uint16_raw_));
    for (const SampleBox& box : {SampleBox{{-1, 0, 0}, {2, 2, 2}}, SampleBox{{6, 0, 0}, {2, 1, 1}},
                                 SampleBox{{0, 4, 0}, {1, 2, 1}}, SampleBox{{0, 0, 0}, {1, 1, 7}},
                                 SampleBox{{0, 0, 0}, {-1, 1, 1}}}) {
        SCOPED_TRACE(describe(box));
        std::vector<std::byte> out(64);
        expect_mentions(message_of<InvalidInput>([&] { file.read(box, out); }),
                        {"box leaves the grid"});
    }
    std::vector<std::byte> out(2 * 2 * 2 * 2 - 1);
    expect_mentions(message_of<InvalidInput>([&] { file.read({{0, 0, 0}, {2, 2, 2}}, out); }),
                    {"output buffer size"});
}

TEST_F(FileSourceRefuses, ParametersAsReadVolumeDoes) {
    const fs::path raw = raw_file(420);
    expect_mentions(message_of<UsageError>([&] {
                        describe_volume_file(raw.string(), {.dims = kDims});
                    }),
                    {"raw input needs --dims and --dtype"});
    expect_mentions(message_of<UsageError>([&] {
                        describe_volume_file(raw.string(),
                                             {.dims = kDims,
                                              .dtype = DType::UInt16,
                                              .spacing_world = Eigen::Vector3d(1, 0, 1)});
                    }),
                    {"--spacing must be three finite positive numbers"});
    const WrittenNrrd w = write_nrrd(dir_.path(), kNrrdCases[0],
                                     raw_nrrd_fields(DType::UInt16, false), std::string(420, 'x'));
    const std::string header = w.header.string();
    expect_mentions(message_of<UsageError>([&] {
                        describe_volume_file(header, {.dtype = DType::Int16});
                    }),
                    {"--dtype int16 disagrees with the NRRD header"});
    expect_mentions(message_of<UsageError>([&] {
                        describe_volume_file(header, {.dims = Eigen::Vector3i(5, 7, 6)});
                    }),
                    {"--dims 5x7x6 disagree"});
    expect_mentions(message_of<UsageError>([&] {
                        describe_volume_file(header, {.big_endian = true});
                    }),
                    {"--big-endian applies to raw input only"});
}

// ------------------------------------------------------------ what is described

TEST(DescribeVolumeFile, NrrdOverridesAndSuggestedIsovalueAreReadVolumes) {
    const TempDir dir;
    const NrrdCase c{.name = "commented", .fields = "# suggested isovalue: 6.5\n"};
    const WrittenNrrd w = write_nrrd(dir.path(), c, raw_nrrd_fields(DType::UInt8, false),
                                     std::string(sample_count(kDims), '\x05'));
    const ReadParams params{.dims = kDims,
                            .dtype = DType::UInt8,
                            .spacing_world = Eigen::Vector3d(3, 2, 1),
                            .origin_world = Eigen::Vector3d(-4, 5, 0.5)};
    // Upper-case extensions are NRRD too.
    const fs::path upper = dir.path() / "COMMENTED.NRRD";
    fs::copy_file(w.header, upper);
    for (const fs::path& p : {w.header, upper}) {
        SCOPED_TRACE(p.string());
        for (const ReadParams& given : {ReadParams{}, params}) {
            const LoadedVolume memory = read_volume(p.string(), given);
            const VolumeFileLayout layout = describe_volume_file(p.string(), given);
            expect_same_geometry(layout.geometry, memory.volume.geometry());
            EXPECT_EQ(layout.suggested_isovalue, memory.suggested_isovalue);
            EXPECT_EQ(layout.suggested_isovalue, 6.5);
        }
    }
}

}  // namespace
}  // namespace isoray
