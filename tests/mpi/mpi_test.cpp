// isoray-mpi under mpirun (oversubscribed on this machine, loopback only):
// for 1 to 4 ranks its file is byte for byte the single-process streamed
// file of `isoray mesh --max-memory` (which stream_cli_test checks against
// the in-memory mesh), uniform and adaptive, NRRD and raw, random and tie
// fields, open and closed; ranks are balanced by surface bricks; a rank that
// fails alone (a non-finite sample only it reads) makes the run fail with
// its message and no output, as do bad files and bad usage.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/volume/generate_volume.h"
#include "tests/support/cli_inputs.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace isoray {
namespace {

namespace fs = std::filesystem;
using test::file_bytes;
using test::quoted;
using test::write_raw;

test::CommandRun mpi(int ranks, const std::string& args) {
    // Open MPI refuses root without these (CI runs as root); --oversubscribe
    // lets 4 ranks share 2 cores.
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    return test::run_command(ISORAY_MPIEXEC, "--oversubscribe -np " +
                                                 std::to_string(ranks) + " '" +
                                                 ISORAY_MPI + "' " + args);
}

test::CommandRun isoray(const std::string& args) {
    return test::run_command(ISORAY_CLI, args);
}

// isoray-mpi at 1..4 ranks against the single-process stream.
void expect_ranks_write_the_stream(const test::TempDir& dir,
                                   const std::string& input,
                                   const std::string& options,
                                   const std::string& name) {
    const fs::path single = dir.path() / (name + ".ply");
    const auto s = isoray("mesh " + input + " " + options +
                          " --max-memory 1G --out " + quoted(single));
    ASSERT_EQ(s.status, 0) << s.out;
    const std::string want = file_bytes(single);
    for (int ranks = 1; ranks <= 4; ++ranks) {
        SCOPED_TRACE(name + " at " + std::to_string(ranks) + " ranks");
        const fs::path out =
            dir.path() / (name + "-" + std::to_string(ranks) + ".ply");
        const fs::path json =
            dir.path() / (name + "-" + std::to_string(ranks) + ".json");
        const auto r =
            mpi(ranks, input + " " + options + " --out " + quoted(out) +
                           " --stats-json " + quoted(json));
        ASSERT_EQ(r.status, 0) << r.out;
        EXPECT_TRUE(file_bytes(out) == want);
        std::ifstream in(json);
        const auto stats = nlohmann::json::parse(in);
        ASSERT_EQ(stats["per_rank"].size(), std::size_t(ranks));
        std::size_t end = 0, numbered = 0;
        for (const auto& rank : stats["per_rank"]) {
            EXPECT_EQ(rank["first_brick"].get<std::size_t>(),
                      end);  // contiguous
            end = rank["end_brick"].get<std::size_t>();
            numbered += rank["numbered"].get<std::size_t>();
        }
        EXPECT_EQ(end, stats["bricks"].get<std::size_t>());
        EXPECT_EQ(numbered, stats["vertices"].get<std::size_t>());
    }
}

TEST(Mpi, EveryRankCountWritesTheSingleProcessStream) {
    test::TempDir dir;
    const std::string nut =
        "--in " + quoted(fs::path(ISORAY_SHARED_DATA_DIR) / "nut.nhdr");
    expect_ranks_write_the_stream(dir, nut, "--close-boundary --brick 8",
                                  "nut");
    const std::string ties = write_raw("gen:random:20:seed=5:levels=4:border=1",
                                       dir.path() / "ties.raw");
    expect_ranks_write_the_stream(dir, ties, "--iso 0.5 --brick 6", "ties");
    const std::string torus =
        write_raw("gen:torus:40", dir.path() / "torus.raw");
    expect_ranks_write_the_stream(
        dir, torus, "--iso 0 --adaptive 1 --brick 8 --close-boundary", "torus");
}

TEST(Mpi, RanksGetEvenShareOfSurfaceBricks) {
    test::TempDir dir;
    // A sphere: most bricks are empty, a volume split would not balance.
    const std::string sphere = write_raw("gen:sphere:64", dir.path() / "s.raw");
    const fs::path json = dir.path() / "s.json";
    const auto r = mpi(4, sphere + " --iso 0 --brick 8 --out " +
                              quoted(dir.path() / "s.ply") + " --stats-json " +
                              quoted(json));
    ASSERT_EQ(r.status, 0) << r.out;
    std::ifstream in(json);
    const auto stats = nlohmann::json::parse(in);
    std::size_t least = SIZE_MAX, most = 0;
    for (const auto& rank : stats["per_rank"]) {
        least = std::min(least, rank["surface_bricks"].get<std::size_t>());
        most = std::max(most, rank["surface_bricks"].get<std::size_t>());
    }
    const std::size_t surface = stats["surface_bricks"].get<std::size_t>();
    EXPECT_GT(surface, 40u);
    EXPECT_LE(most - least, surface / 10) << most << " against " << least;
}

TEST(Mpi, AFailingRankFailsTheRunWithItsMessageAndNoOutput) {
    test::TempDir dir;
    const fs::path out = dir.path() / "out.ply";
    // A NaN in the last sample: only the last rank's share of the first pass
    // reads it.
    std::vector<float> v(24 * 24 * 24, 0.25f);
    for (int i = 8; i < 16; ++i)
        v[std::size_t(i * 24 * 24 + i * 24 + i)] = 1.0f;
    v.back() = std::nanf("");
    std::ofstream(dir.path() / "nan.raw", std::ios::binary)
        .write(reinterpret_cast<const char*>(v.data()),
               std::streamsize(v.size() * 4));
    const std::string nan = "--in " + quoted(dir.path() / "nan.raw") +
                            " --dims 24 24 24 --dtype float32";
    auto r = mpi(3, nan + " --iso 0.5 --brick 8 --out " + quoted(out));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("rank 2: a non-finite sample"), std::string::npos)
        << r.out;
    // A file shorter than its dims.
    r = mpi(2, "--in " + quoted(dir.path() / "nan.raw") +
                   " --dims 24 24 25 --dtype float32 --iso 0.5 --out " +
                   quoted(out));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("truncated"), std::string::npos) << r.out;
    r = mpi(2, "--in " + quoted(dir.path() / "missing.raw") +
                   " --dims 8 8 8 --dtype float32 --iso 0.5 --out " +
                   quoted(out));
    EXPECT_EQ(r.status, 1) << r.out;
    for (const std::string& bad :
         {std::string("--brick 2"), std::string("--out x.obj"),
          std::string("--adaptive 1 --brick 12"), std::string("--threads 0"),
          std::string("--bogus")}) {
        r = mpi(2, nan + " --iso 0.5 --out " + quoted(out) + " " + bad);
        EXPECT_EQ(r.status, 2) << bad << ": " << r.out;
    }
    for (const auto& e : fs::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().extension(), ".raw") << e.path();
}

}  // namespace
}  // namespace isoray
