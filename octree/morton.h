#pragma once
//! \file
//! \brief Morton (Z-order) keys for up to 21 bits per axis (63-bit codes).
//!
//! Bit 3b+0 of a code is bit b of x, 3b+1 of y, 3b+2 of z, so sorting codes
//! sorts cells in Z-order with x varying fastest inside each octant.

#include <cstdint>

namespace isoray::octree {

//! Spreads the low 21 bits of v so that bit b lands on bit 3b.
constexpr std::uint64_t spread_bits3(std::uint64_t v) {
    v &= 0x1fffffULL;
    v = (v | v << 32) & 0x1f00000000ffffULL;
    v = (v | v << 16) & 0x1f0000ff0000ffULL;
    v = (v | v << 8) & 0x100f00f00f00f00fULL;
    v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
    v = (v | v << 2) & 0x1249249249249249ULL;
    return v;
}

//! Inverse of spread_bits3: gathers bits 0, 3, 6, ... into the low 21 bits.
constexpr std::uint64_t compact_bits3(std::uint64_t v) {
    v &= 0x1249249249249249ULL;
    v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ULL;
    v = (v ^ (v >> 4)) & 0x100f00f00f00f00fULL;
    v = (v ^ (v >> 8)) & 0x1f0000ff0000ffULL;
    v = (v ^ (v >> 16)) & 0x1f00000000ffffULL;
    v = (v ^ (v >> 32)) & 0x1fffffULL;
    return v;
}

constexpr std::uint64_t morton_encode(std::uint32_t x, std::uint32_t y,
                                      std::uint32_t z) {
    return spread_bits3(x) | spread_bits3(y) << 1 | spread_bits3(z) << 2;
}

struct MortonXyz {
    std::uint32_t x = 0, y = 0, z = 0;
};

constexpr MortonXyz morton_decode(std::uint64_t code) {
    return {static_cast<std::uint32_t>(compact_bits3(code)),
            static_cast<std::uint32_t>(compact_bits3(code >> 1)),
            static_cast<std::uint32_t>(compact_bits3(code >> 2))};
}

}  // namespace isoray::octree
