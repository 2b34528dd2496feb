#pragma once
//! \file
//! \brief Drops the vertices no face references: the faces are renumbered
//! in place and the kept vertices' old indices returned in ascending
//! order, so a caller gathers whatever it holds per vertex (positions,
//! flags, cells) in one pass. Used by both meshers' clean-up.

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "engine/detail/huge_pages.h"

namespace isoray {

//! `n`: the number of vertices the faces index. Returns kept[new] = old.
inline std::vector<std::uint32_t> compact_vertices(
    std::size_t n, std::vector<std::array<std::uint32_t, 3>>& tris,
    std::vector<std::array<std::uint32_t, 4>>& quads) {
    constexpr std::uint32_t kUnused = 0xffffffffu;
    // old → new; first a "referenced" mark (0). On huge pages: n is the
    // fine mesh's vertex count for the adaptive mesher (huge_pages.h).
    std::vector<std::uint32_t> index;
    detail::assign_on_huge_pages(index, n, kUnused);
    for (const auto& t : tris)
        for (auto x : t) index[x] = 0;
    for (const auto& q : quads)
        for (auto x : q) index[x] = 0;
    std::vector<std::uint32_t> kept;
    kept.reserve(std::size_t(std::count(index.begin(), index.end(), 0u)));
    for (std::size_t v = 0; v < n; ++v)
        if (index[v] == 0) {
            index[v] = std::uint32_t(kept.size());
            kept.push_back(std::uint32_t(v));
        }
    for (auto& t : tris)
        for (auto& x : t) x = index[x];
    for (auto& q : quads)
        for (auto& x : q) x = index[x];
    return kept;
}

}  // namespace isoray
