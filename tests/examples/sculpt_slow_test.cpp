// The sculpt example as a user first runs it: no arguments, the shipped
// script on the default world, from an empty folder.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/glb_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/run_command.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;

TEST(SculptCli, WithNoArgumentsRunsTheShippedScriptAndWritesEverything) {
    const isoray::test::TempDir dir;
    const isoray::test::CommandRun r = isoray::test::run_command(SCULPT_CLI, "", dir.path().string());
    ASSERT_EQ(r.status, 0) << r.out;
    const fs::path out = dir.path() / "sculpt-out";
    for (const char* f : {"world.glb", "world.png", "edits.json", "latency.png"})
        EXPECT_TRUE(fs::exists(out / f)) << f;
    std::ifstream f(out / "edits.json");
    const nlohmann::json j = nlohmann::json::parse(f);
    EXPECT_EQ(j["edits"].size(), 200u);
    EXPECT_GT(j["player_moves"].size(), 0u);
    EXPECT_TRUE(j["equals_fresh_mesh"].get<bool>());
    const isoray::test::WeldedGlb glb = isoray::test::weld_glb(out / "world.glb");
    EXPECT_EQ(glb.mesh.points_world.size(), j["vertices"].get<std::size_t>());
    EXPECT_TRUE(isoray::test::is_closed(glb.mesh));
    EXPECT_TRUE(isoray::test::is_two_manifold(glb.mesh));
}

}  // namespace
