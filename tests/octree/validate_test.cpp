#include "octree/validate.h"

#include <gtest/gtest.h>

#include <vector>

#include "tests/octree/random_trees.h"

namespace isoray::octree {
namespace {

// Root 4³ (depth 2) over a 3×4×4 data box: the eight level-1 octants tile it.
std::vector<CellKey> octants() {
    std::vector<CellKey> v;
    for (int k = 0; k < 8; ++k) v.push_back(CellKey{}.child(k));
    return v;
}

TEST(Validate, AcceptsBuiltTreesAndAnOctantTiling) {
    EXPECT_TRUE(check_leaf_set(make_root_box({3, 4, 4}), octants()).is_valid);
    const Octree tree = testing::random_tree({37, 20, 9}, 2);
    EXPECT_TRUE(check_invariants(tree).is_valid);
}

TEST(Validate, ReportsGapOverlapPaddingAndOrder) {
    const RootBox box = make_root_box({3, 4, 4});
    std::vector<CellKey> gap = octants();
    gap.pop_back();
    EXPECT_FALSE(check_leaf_set(box, gap).is_valid);

    std::vector<CellKey> overlap = octants();
    overlap.insert(overlap.begin() + 1, overlap[0].child(7));
    const InvariantReport r = check_leaf_set(box, overlap);
    EXPECT_FALSE(r.is_valid);
    EXPECT_NE(r.first_violation.find("overlaps"), std::string::npos);

    std::vector<CellKey> swapped = octants();
    std::swap(swapped[2], swapped[3]);
    EXPECT_FALSE(check_leaf_set(box, swapped).is_valid);

    // n_x = 1: octants with x index 1 lie wholly in the padding.
    EXPECT_FALSE(check_leaf_set(make_root_box({1, 4, 4}), octants()).is_valid);

    std::vector<CellKey> too_deep = {CellKey{3, {0, 0, 0}}};
    EXPECT_FALSE(check_leaf_set(box, too_deep).is_valid);
}

}  // namespace
}  // namespace isoray::octree
