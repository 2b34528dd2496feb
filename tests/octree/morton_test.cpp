#include "octree/morton.h"

#include <gtest/gtest.h>

namespace isoray::octree {
namespace {

// Exhaustive over 0..31 per axis: decode ∘ encode is the identity and the
// code equals the bit-by-bit interleaving written out naively.
TEST(Morton, EncodeInterleavesBitsAndDecodeInvertsIt) {
    for (std::uint32_t z = 0; z < 32; ++z)
        for (std::uint32_t y = 0; y < 32; ++y)
            for (std::uint32_t x = 0; x < 32; ++x) {
                std::uint64_t naive = 0;
                for (int b = 0; b < 5; ++b) {
                    naive |= std::uint64_t((x >> b) & 1) << (3 * b);
                    naive |= std::uint64_t((y >> b) & 1) << (3 * b + 1);
                    naive |= std::uint64_t((z >> b) & 1) << (3 * b + 2);
                }
                const std::uint64_t code = morton_encode(x, y, z);
                ASSERT_EQ(code, naive);
                const MortonXyz d = morton_decode(code);
                ASSERT_EQ(d.x, x);
                ASSERT_EQ(d.y, y);
                ASSERT_EQ(d.z, z);
            }
}

TEST(Morton, Uses21BitsPerAxis) {
    const std::uint32_t m = (1u << 21) - 1;
    const MortonXyz d = morton_decode(morton_encode(m, 0, m));
    EXPECT_EQ(d.x, m);
    EXPECT_EQ(d.y, 0u);
    EXPECT_EQ(d.z, m);
    EXPECT_EQ(morton_encode(m, m, m), (std::uint64_t{1} << 63) - 1);
}

}  // namespace
}  // namespace isoray::octree
