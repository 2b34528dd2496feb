// tie_topology_test.cpp's near-critical isovalues on all its fields (slow
// label): integer fields of seeds 1 to 8, sizes 6 to 13.

#include <gtest/gtest.h>

#include "tests/support/tie_checks.h"

namespace isoray {
namespace {

TEST(Ties, NearCriticalIsovaluesGiveCleanClosedManifoldsWithTheirTopologyOnEightFields) {
    test::expect_near_critical_isovalues_clean_with_their_topology(1, 8);
}

}  // namespace
}  // namespace isoray
