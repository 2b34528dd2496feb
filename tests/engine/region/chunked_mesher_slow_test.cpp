// The adaptive chunked mesher under random edits (slow: minutes under the
// sanitizers' debug builds).

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "engine/region/chunked_mesher.h"
#include "tests/support/adaptive_checks.h"
#include "tests/support/chunked_checks.h"

namespace isoray {
namespace {

using test::expect_whole_mesh;
using test::random_edit;
using test::same_mesh;

// The adaptive mesher's bricks: after random edits (smooth and tie fields,
// closed and open, edits below the minimum and on the grid's box) the
// stitched mesh is the adaptive region mesh of the edited grid, every
// brick's mesh and leaves are those of a chunked mesher built afresh, and
// the changed bricks are exactly those whose meshes differ.
TEST(ChunkedMesher, AdaptiveRandomEditsKeepTheWholeMeshAndReportTheChangedBricks) {
    std::mt19937 rng(1221);
    for (int variant = 0; variant < 4; ++variant) {
        SCOPED_TRACE(variant);
        Volume vol = test::upsampled_random(5, 10, 20 + variant);
        if (variant % 2 == 1)
            for (double& x : vol.samples<double>()) x = std::round(8 * x) / 8;
        AdaptiveRegionParams p;
        p.adaptive = {.isovalue = 0.5, .tolerance = 1.0, .close_boundary = variant < 2,
                      .embedded = variant != 1};
        p.brick = 8;
        VolumeSource source(vol.view());
        ChunkedMesher m(source, {.adaptive = p});
        std::size_t changed_total = 0, coarse = 0, far = 0, remeshed = 0;
        for (int edit = 0; edit < 3; ++edit) {
            const SampleBox box = random_edit(vol, rng, 6, 8, edit == 1 && variant == 1);
            source.samples_changed();
            std::vector<RegionMesh> before;
            for (std::size_t b = 0; b < m.brick_count(); ++b) before.push_back(m.brick_mesh(b));
            const ChunkUpdate u = m.update(box);
            changed_total += u.changed.size();
            expect_whole_mesh(m, source, p);
            const ChunkedMesher fresh(source, {.adaptive = p});
            std::vector<std::size_t> differ;
            for (std::size_t b = 0; b < m.brick_count(); ++b) {
                EXPECT_TRUE(same_mesh(fresh.brick_mesh(b), m.brick_mesh(b))) << "brick " << b;
                EXPECT_TRUE(fresh.brick_leaves(b).leaves == m.brick_leaves(b).leaves);
                coarse += m.brick_leaves(b).leaves.size();
                if (!same_mesh(before[b], fresh.brick_mesh(b))) differ.push_back(b);
            }
            EXPECT_EQ(u.changed, differ) << "edit " << edit;
            // Remeshed: bricks whose copy (kBrickHalo cells around) holds a
            // cell of a changed sample, and the bricks next to those whose
            // leaves changed; none farther (unless the padding changed).
            const int reach = kBrickHalo + p.brick + 1;
            const bool below_minimum = edit == 1 && variant == 1;
            for (const std::size_t b : below_minimum ? std::vector<std::size_t>{} : u.remeshed) {
                const CellBox& x = m.brick_box(b);
                far += ((x.lo.array() > (box.lo + box.dims).array() + reach) ||
                        (x.hi.array() < box.lo.array() - reach))
                           .any();
            }
            remeshed += u.remeshed.size();
            if (HasFailure()) return;
        }
        EXPECT_GT(changed_total, 0u);
        if (variant % 2 == 0) {  // ties can leave no coarse leaf
            EXPECT_GT(coarse, 0u);
        }
        EXPECT_EQ(far, 0u);
        EXPECT_LT(remeshed, 5 * m.brick_count());
    }
}

// Staged changes on a random and a tie field, one and three jobs at a
// time (the torus is in chunked_mesher_test.cpp).
TEST(ChunkedMesher, StagedLevelOfDetailOnRandomAndTieFieldsIsTheOneShotOne) {
    test::expect_staged_is_one_shot(test::upsampled_random(6, 6, 31), 0.5, {1, 3});
    Volume ties = test::upsampled_random(6, 6, 32);
    for (double& x : ties.samples<double>()) x = std::round(4 * x) / 4;
    test::expect_staged_is_one_shot(ties, 0.5, {1, 3});  // may keep every leaf
}

// Kept work on a tie field (the random field is in chunked_mesher_test.cpp).
TEST(ChunkedMesher, KeptWorkOnATieFieldGivesTheSameMeshes) {
    Volume ties = test::upsampled_random(5, 6, 41);
    for (double& x : ties.samples<double>()) x = std::round(4 * x) / 4;
    test::expect_kept_work_changes_no_bit(std::move(ties), 78);
}

}  // namespace
}  // namespace isoray
