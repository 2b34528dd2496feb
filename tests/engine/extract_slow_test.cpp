// extract_test.cpp's comparisons on larger inputs (slow label): every
// method and option against its per-method call on the nut and a 20³
// random field, and the thread counts on a 48³ gyroid.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "engine/io/read_volume.h"
#include "tests/support/extract_checks.h"

namespace isoray {
namespace {

TEST(Extract, EveryMethodAndOptionGivesThePerMethodMeshBitForBitOnLargerInputs) {
    std::vector<test::ExtractInput> in;
    in.push_back(
        {"nut", read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/nut.nhdr").volume, 127.5});
    in.push_back({"random", read_volume("gen:random:20:seed=3").volume, 0.5});
    int meshes = 0;
    for (const test::ExtractInput& x : in)
        meshes += test::expect_every_method_and_option_is_the_per_method_mesh(x);
    RecordProperty("meshes", meshes);
}

TEST(Extract, ThreadCountsGiveTheSameMeshOnALargerGyroid) {
    test::expect_thread_counts_give_the_same_mesh(read_volume("gen:gyroid:48").volume, 0.0);
}

}  // namespace
}  // namespace isoray
