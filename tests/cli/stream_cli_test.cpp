// `isoray mesh --max-memory`, end to end against the built binary: the file
// it writes, read back, is the mesh the same command writes without the
// limit (uniform, adaptive by the same bricks; NRRD and raw inputs, random
// and tie fields, open and closed, quads), a closed 2-manifold as written
// where the field is closed, the same bytes at any thread count; its peak
// memory is within the limit; bad input and bad usage exit 1 and 2 with
// nothing written.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/io/read_polygon_soup.h"
#include "engine/volume/generate_volume.h"
#include "tests/support/cli_inputs.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/region_checks.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;
using test::file_bytes;
using test::quoted;
using test::write_raw;

test::CommandRun isoray(const std::string& args) {
    return test::run_command(ISORAY_CLI, args);
}

IndexedMesh read_back(const fs::path& p) { return read_polygon_soup(p).mesh; }

// Meshes `input` with `options` whole, and by bricks within a limit with
// `bricks` too; the two files read back are the same mesh. Returns the
// streamed one.
IndexedMesh expect_streamed_is_whole(const test::TempDir& dir,
                                     const std::string& input,
                                     const std::string& options,
                                     const std::string& bricks,
                                     const std::string& name) {
    const fs::path whole = dir.path() / (name + "-whole.ply");
    const fs::path streamed = dir.path() / (name + "-streamed.ply");
    const auto a =
        isoray("mesh " + input + " " + options + " --out " + quoted(whole));
    EXPECT_EQ(a.status, 0) << a.out;
    const auto b =
        isoray("mesh " + input + " " + options + " " + bricks +
               " --max-memory 300M --out " + quoted(streamed) +
               " --stats-json " + quoted(dir.path() / (name + ".json")));
    EXPECT_EQ(b.status, 0) << b.out;
    if (a.status != 0 || b.status != 0) return {};
    const IndexedMesh got = read_back(streamed);
    EXPECT_TRUE(test::canonical_by_position(got) ==
                test::canonical_by_position(read_back(whole)))
        << name;
    EXPECT_GT(got.face_count(), 0u);
    const auto stats =
        nlohmann::json::parse(file_bytes(dir.path() / (name + ".json")));
#ifndef __SANITIZE_ADDRESS__
    // Not under AddressSanitizer: its quarantine keeps freed blocks (256 MiB
    // by default) and its shadow memory counts in the RSS, neither of them
    // the mesher's. The README's job runs this check in release, and the
    // 4 GiB slow test holds a tighter one.
    EXPECT_LE(stats["stream"]["peak_rss_bytes"].get<std::size_t>(),
              std::size_t(300) << 20);
#endif
    EXPECT_EQ(stats["vertices"].get<std::size_t>(), got.points_world.size());
    return got;
}

TEST(StreamCli, StreamedFilesAreTheWholeMeshForNrrdAndRawInputs) {
    test::TempDir dir;
    const std::string nut =
        "--in " + quoted(fs::path(ISORAY_SHARED_DATA_DIR) / "nut.nhdr");
    const IndexedMesh closed = expect_streamed_is_whole(
        dir, nut, "--close-boundary", "--brick 16", "nut-closed");
    EXPECT_TRUE(test::is_closed(closed));
    EXPECT_TRUE(test::is_two_manifold(closed));
    expect_streamed_is_whole(dir, nut, "", "--brick 8", "nut-open");
    expect_streamed_is_whole(dir, nut, "--faces quads --allow-crossings",
                             "--brick 8", "nut-quads");
    const std::string random =
        write_raw("gen:random:20:seed=6", dir.path() / "random.raw");
    const IndexedMesh r = expect_streamed_is_whole(
        dir, random, "--iso 0.5 --close-boundary", "--brick 6", "random");
    EXPECT_TRUE(test::is_closed(r));
    EXPECT_TRUE(test::is_two_manifold(r));
    const std::string ties = write_raw("gen:random:18:seed=2:levels=4:border=1",
                                       dir.path() / "ties.raw");
    const IndexedMesh t = expect_streamed_is_whole(
        dir, ties, "--iso 0.5 --close-boundary", "--brick 5", "ties");
    EXPECT_TRUE(test::is_closed(t));
    EXPECT_TRUE(test::is_two_manifold(t));
}

TEST(StreamCli, AdaptiveStreamedFilesAreTheSameBricksMeshedWhole) {
    test::TempDir dir;
    const std::string torus =
        write_raw("gen:torus:40", dir.path() / "torus.raw");
    const IndexedMesh m = expect_streamed_is_whole(
        dir, torus, "--iso 0 --adaptive 1 --brick 8 --close-boundary", "",
        "torus");
    EXPECT_TRUE(test::is_closed(m));
    EXPECT_EQ(test::euler_characteristic(m), 0);
    const std::string ties = write_raw("gen:random:17:seed=8:levels=4:border=1",
                                       dir.path() / "ties.raw");
    expect_streamed_is_whole(
        dir, ties, "--iso 0.5 --adaptive 1 --brick 8 --close-boundary", "",
        "ties");
}

TEST(StreamCli, TheSameBytesAtAnyThreadCount) {
    test::TempDir dir;
    const std::string nut =
        "--in " + quoted(fs::path(ISORAY_SHARED_DATA_DIR) / "nut.nhdr");
    std::string first;
    for (int threads : {1, 2, 3}) {
        std::string name = std::to_string(threads);
        name += ".ply";
        const fs::path out = dir.path() / name;
        const auto r =
            isoray("mesh " + nut + " --brick 8 --max-memory 200M --threads " +
                   std::to_string(threads) + " --out " + quoted(out));
        ASSERT_EQ(r.status, 0) << r.out;
        if (first.empty()) first = file_bytes(out);
        EXPECT_EQ(file_bytes(out), first) << threads;
    }
}

TEST(StreamCli, BadInputExitsOneAndBadUsageTwoWithNothingWritten) {
    test::TempDir dir;
    const fs::path out = dir.path() / "out.ply";
    const std::string random =
        write_raw("gen:random:10:seed=1", dir.path() / "r.raw");
    // A truncated file: the header says more samples than there are.
    fs::resize_file(dir.path() / "r.raw",
                    fs::file_size(dir.path() / "r.raw") - 8);
    auto r =
        isoray("mesh " + random +
               " --iso 0.5 --max-memory 100M --brick 8 --out " + quoted(out));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
    // A non-finite sample.
    std::vector<double> nan(8 * 8 * 8, 0.25);
    nan[100] = std::nan("");
    std::ofstream(dir.path() / "nan.raw", std::ios::binary)
        .write(reinterpret_cast<const char*>(nan.data()),
               std::streamsize(nan.size() * 8));
    r = isoray("mesh --in " + quoted(dir.path() / "nan.raw") +
               " --dims 8 8 8 --dtype float64 --iso 0.5 --max-memory 100M "
               "--brick 8 --out " +
               quoted(out));
    EXPECT_EQ(r.status, 1) << r.out;
    const std::string ok = write_raw("gen:sphere:12", dir.path() / "s.raw");
    for (const std::string& bad :
         {std::string("--max-memory 1K"),
          std::string("--max-memory 40M --brick 512"),
          std::string("--max-memory lots"),
          std::string("--max-memory 100M --simplify 0.5"),
          std::string("--max-memory 100M --method mc"),
          std::string("--max-memory 100M --brick 2"),
          std::string("--max-memory 100M --adaptive 1 --brick 12")}) {
        r = isoray("mesh " + ok + " --iso 0 " + bad + " --out " + quoted(out));
        EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    }
    r = isoray("mesh --in gen:sphere:12 --max-memory 100M --out " +
               quoted(out));
    EXPECT_EQ(r.status, 2) << r.out;
    r = isoray("mesh " + ok + " --iso 0 --max-memory 100M --out " +
               quoted(dir.path() / "out.obj"));
    EXPECT_EQ(r.status, 2) << r.out;
    // Nothing but the inputs is in the folder.
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().extension(), ".raw") << e.path();
}

}  // namespace
}  // namespace isoray
