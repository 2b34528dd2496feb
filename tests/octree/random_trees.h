#pragma once
// Test fixtures for octree/: reproducible random adaptive trees.

#include <cstdint>

#include "octree/cell_key.h"
#include "octree/subdivide.h"

namespace isoray::octree::testing {

// SplitMix64 finaliser: a well-mixed hash of one 64-bit word.
constexpr std::uint64_t mix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

// Splits every cell above `min_level`, and below it a pseudo-random
// `percent` of cells, decided by a hash of (seed, key) so that the tree is
// a pure function of the seed (and thread-count independent).
struct RandomSplit {
    std::uint64_t seed = 0;
    int min_level = 1;
    int percent = 40;
    bool operator()(const CellKey& key) const {
        if (key.level < min_level) return true;
        const std::uint64_t h =
            mix64(seed ^ mix64(key.morton() ^ std::uint64_t{key.level} << 60));
        return static_cast<int>(h % 100) < percent;
    }
};

inline Octree random_tree(const IndexXyz& dims, std::uint64_t seed,
                          int percent = 40, int min_level = 1) {
    return subdivide({.dims_finest = dims},
                     RandomSplit{seed, min_level, percent})
        .tree;
}

}  // namespace isoray::octree::testing
