// dual_contour_test.cpp's real-volume check on every shared volume (slow
// label): the larger ones take minutes under the sanitizers.

#include <gtest/gtest.h>

#include "tests/support/dual_checks.h"

namespace isoray {
namespace {

// brainsmall at 30 equals many samples exactly (ties), at 30.5 none.
TEST(DualContour, EveryRealVolumeIsCleanAndExact) {
    test::expect_real_volumes_clean_and_exact(
        {{"nut.nhdr", 127.5}, {"em_1c3w.nhdr", 0.09}, {"heart.nhdr", 100.5},
         {"water.nhdr", 0.05}, {"imide.nhdr", 0.25}, {"dx_mri.nhdr", 10500.5},
         {"brainsmall.nhdr", 30.5}, {"brainsmall.nhdr", 30.0}});
}

}  // namespace
}  // namespace isoray
