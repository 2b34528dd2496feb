#pragma once
//! \file
//! \brief Random cells for property tests: every sign case in turn, with a
//! few magnitude distributions so that rare configurations (tunnels, 13.x)
//! are reached, not only the typical ones.

#include <array>
#include <cmath>
#include <random>

#include "engine/cell/cell_field.h"

namespace isoray::testing {

//! Cell i has sign case i % 256 (bit k ⇔ T_k ≥ 0) and magnitudes drawn from
//! distribution (i / 256) % 4: uniform, cubed (many small), a random
//! bilinear-ish "smooth" field forced to the signs, and log-uniform.
inline CellValues random_cell(std::mt19937_64& rng, long long i) {
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    const int sign_case = int(i % 256);
    const int kind = int(i / 256 % 4);
    CellValues t{};
    std::array<double, 8> smooth{};
    if (kind == 2) {
        // Smooth field: a random linear + quadratic function sampled at the
        // corners gives correlated magnitudes, as in real data.
        std::normal_distribution<double> g(0.0, 1.0);
        const double c[7] = {g(rng), g(rng), g(rng), g(rng), g(rng), g(rng), g(rng)};
        for (int k = 0; k < 8; ++k) {
            const auto& o = cube::kCornerOffset[k];
            const double x = o[0] - 0.5, y = o[1] - 0.5, z = o[2] - 0.5;
            smooth[k] = c[0] + c[1] * x + c[2] * y + c[3] * z + c[4] * x * y +
                        c[5] * y * z + c[6] * x * z;
        }
    }
    for (int k = 0; k < 8; ++k) {
        double m = 0.0;
        switch (kind) {
            case 0: m = unit(rng); break;
            case 1: m = std::pow(unit(rng), 3.0); break;
            case 2: m = std::abs(smooth[k]) + 1e-3 * unit(rng); break;
            default: m = std::pow(10.0, -3.0 * unit(rng)); break;
        }
        m = std::max(m, 1e-9);
        t[k] = (sign_case >> k & 1) ? m : -m;
    }
    return t;
}

}  // namespace isoray::testing
