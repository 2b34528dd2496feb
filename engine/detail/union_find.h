#pragma once
//! \file
//! \brief Union–find over indices 0…n−1 (path halving; each set's root is
//! its smallest index, so roots do not depend on the order of unions).
//!
//! One implementation over any index storage: `UnionFind` (a vector,
//! reusable through reset()) for meshes and octree windows, `SmallUnionFind`
//! (a fixed array) for the 8 corners of a cell, where it is hot.

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <numeric>
#include <vector>

namespace isoray::detail {

template <class Storage>
struct BasicUnionFind {
    using Index = typename Storage::value_type;
    Storage parent;

    Index find(Index x) {
        while (parent[std::size_t(x)] != x)
            x = parent[std::size_t(x)] = parent[std::size_t(parent[std::size_t(x)])];
        return x;
    }
    void unite(Index a, Index b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
    }
};

struct UnionFind : BasicUnionFind<std::vector<std::uint32_t>> {
    UnionFind() = default;
    explicit UnionFind(std::size_t n) { reset(n); }
    //! n singletons, keeping the capacity (for a thread_local set reused).
    void reset(std::size_t n) {
        parent.resize(n);
        std::iota(parent.begin(), parent.end(), std::uint32_t{0});
    }
};

template <std::size_t N>
struct SmallUnionFind : BasicUnionFind<std::array<std::int8_t, N>> {
    SmallUnionFind() {
        std::iota(this->parent.begin(), this->parent.end(), std::int8_t{0});
    }
};

}  // namespace isoray::detail
