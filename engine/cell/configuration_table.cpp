#include "engine/cell/configuration_table.h"

namespace isoray {
namespace {

constexpr std::array<std::array<int, 3>, 6> kAxisPermutations = {{
    {0, 1, 2}, {1, 2, 0}, {2, 0, 1},  // even
    {0, 2, 1}, {2, 1, 0}, {1, 0, 2},  // odd
}};

constexpr std::array<CubeSymmetry, 48> build_symmetries() {
    std::array<CubeSymmetry, 48> out{};
    int n = 0;
    for (int p = 0; p < 6; ++p)
        for (int flips = 0; flips < 8; ++flips) {
            CubeSymmetry s;
            for (int k = 0; k < 8; ++k) {
                std::array<int, 3> o{};
                for (int axis = 0; axis < 3; ++axis)
                    o[axis] = cube::kCornerOffset[k][kAxisPermutations[p][axis]] ^
                              ((flips >> axis) & 1);
                s.corner[k] = std::uint8_t(cube::corner_at(o[0], o[1], o[2]));
            }
            const int flip_count =
                (flips & 1) + ((flips >> 1) & 1) + ((flips >> 2) & 1);
            s.is_rotation = ((p >= 3) + flip_count) % 2 == 0;
            out[n++] = s;
        }
    return out;
}

constexpr std::array<CubeSymmetry, 48> kSymmetries = build_symmetries();

constexpr cube::SignCase apply_constexpr(const CubeSymmetry& s,
                                         cube::SignCase c) {
    unsigned out = 0;
    for (int k = 0; k < 8; ++k)
        if (c >> k & 1) out |= 1u << s.corner[k];
    return cube::SignCase(out);
}

constexpr cube::SignCase canonical(cube::SignCase c, bool rotations_only) {
    cube::SignCase best = 0xFF;
    for (const CubeSymmetry& s : kSymmetries) {
        if (rotations_only && !s.is_rotation) continue;
        for (cube::SignCase x : {c, complement(c)}) {
            const cube::SignCase y = apply_constexpr(s, x);
            if (y < best) best = y;
        }
    }
    return best;
}

constexpr cube::SignCase mask(std::initializer_list<int> corners) {
    unsigned m = 0;
    for (int k : corners) m |= 1u << k;
    return cube::SignCase(m);
}

// One representative positive set per sign class 0–13 (the classic
// Marching Cubes classes, Lorensen & Cline 1987); 14 is the mirror image
// (x → 1 − x) of 11's {0,1,2,6}.
constexpr std::array<cube::SignCase, 15> kRepresentatives = {
    mask({}),           mask({0}),          mask({0, 1}),
    mask({0, 2}),       mask({0, 6}),       mask({0, 1, 2}),
    mask({0, 1, 6}),    mask({0, 2, 5}),    mask({0, 1, 2, 3}),
    mask({0, 1, 3, 4}), mask({0, 1, 6, 7}), mask({0, 1, 2, 6}),
    mask({0, 1, 2, 7}), mask({0, 2, 5, 7}), mask({1, 0, 3, 7}),
};

constexpr std::array<SignCaseClass, 256> build_classes() {
    std::array<cube::SignCase, 15> rep_rotation{}, rep_full{};
    for (int r = 0; r < 15; ++r) {
        rep_rotation[r] = canonical(kRepresentatives[r], true);
        rep_full[r] = canonical(kRepresentatives[r], false);
    }
    std::array<SignCaseClass, 256> out{};
    for (int c = 0; c < 256; ++c) {
        SignCaseClass k;
        k.canonical_rotation = canonical(cube::SignCase(c), true);
        k.canonical_full = canonical(cube::SignCase(c), false);
        for (int r = 0; r < 15; ++r) {
            if (rep_rotation[r] == k.canonical_rotation)
                k.mc_case = std::uint8_t(r);
        }
        for (int r = 0; r < 14; ++r) {
            if (rep_full[r] == k.canonical_full)
                k.sign_class = std::uint8_t(r);
        }
        out[c] = k;
    }
    return out;
}

constexpr std::array<SignCaseClass, 256> kClasses = build_classes();

}  // namespace

const std::array<CubeSymmetry, 48>& cube_symmetries() { return kSymmetries; }

cube::SignCase apply(const CubeSymmetry& s, cube::SignCase c) {
    return apply_constexpr(s, c);
}

const SignCaseClass& sign_case_class(cube::SignCase c) { return kClasses[c]; }

const std::array<cube::SignCase, 15>& mc_case_representatives() {
    return kRepresentatives;
}

}  // namespace isoray
