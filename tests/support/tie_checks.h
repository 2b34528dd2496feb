#pragma once
// The tie suites' fields and near-critical isovalues (tie_topology_test.cpp
// on small fields, tie_topology_slow_test.cpp on the larger ones).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "engine/uniform/dual_contour.h"
#include "tests/support/cell_graph_topology.h"
#include "tests/support/dual_checks.h"
#include "tests/support/mesh_checks.h"
#include "tests/support/volume_helpers.h"

namespace isoray::test {

struct TieField {
    std::string name;
    Volume volume;
    double iso = 0;
    double quantum = 0;  // sample values are multiples of it (field units)
};

// Bordered random field of uint8 levels 0..levels at an integer isovalue.
inline TieField integer_field(int n, int levels, int iso, std::uint32_t seed) {
    VolumeGeometry g;
    g.dims = Eigen::Vector3i(n, n + 1, n - 1);
    TieField f{"integer n=" + std::to_string(n) + " levels=" +
                   std::to_string(levels) + " seed=" + std::to_string(seed),
               Volume(g, DType::UInt8), double(iso), 1.0};
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> level(0, levels);
    auto s = f.volume.samples<std::uint8_t>();
    for (int k = 0; k < g.dims.z(); ++k)
        for (int j = 0; j < g.dims.y(); ++j)
            for (int i = 0; i < g.dims.x(); ++i) {
                const bool border = i == 0 || j == 0 || k == 0 ||
                                    i + 1 == g.dims.x() || j + 1 == g.dims.y() ||
                                    k + 1 == g.dims.z();
                s[std::size_t((k * g.dims.y() + j) * g.dims.x() + i)] =
                    std::uint8_t(border ? 0 : level(rng));
            }
    return f;
}

// Isovalues within rounding of a critical value without equalling it: just
// above or below a sample value (0 and 1, by 1e-300 up to 1e-10 of the
// range, or one ulp, or a subnormal above 0) and just above or below a face saddle value (0.5 on
// data of 0, 1 and 2, where corners 0, 1, 0, 1 around a face meet). The
// surface passes closer to a sample, or to a straight segment, than double
// precision resolves; the mesh must still be a clean closed 2-manifold with
// the field's own topology at that isovalue (no sample equals it, so the
// per-cell classification at iso is the reference), its vertices exact or
// on the tie-perturbed surface and counted, none left shallow.
inline std::vector<double> near_critical_isovalues() {
    std::vector<double> out;
    const auto add = [&](double iso, double base) {
        if (iso != base) out.push_back(iso);  // 1 + 1e-16 rounds to 1
    };
    for (double d : {1e-300, 1e-100, 1e-16, 1e-15, 1e-13, 4.5e-13, 1e-10}) {
        add(0 + d, 0);  // below 0 or above 2 there is no surface
        add(2 - d, 2);
        for (double base : {1.0, 0.5}) {
            add(base + d, base);
            add(base - d, base);
        }
    }
    for (double base : {1.0, 0.5}) {
        out.push_back(std::nextafter(base, 2.0));
        out.push_back(std::nextafter(base, 0.0));
    }
    // Subnormal: T = −iso at the zeros would round to 0 under any fraction.
    for (double d : {std::numeric_limits<double>::denorm_min(), 1e-310, 1e-200})
        out.push_back(d);
    return out;
}

// Integer fields of levels 0..2, seeds first..last (sizes 5 + seed), at
// each near-critical isovalue, closed: a clean closed 2-manifold with the
// topology of the per-cell classification at that isovalue, every vertex
// exact or tie-perturbed, none shallow. The placements take turns (each
// isovalue meets both over two seeds or more), which halves the sanitizer
// jobs' time.
inline void expect_near_critical_isovalues_clean_with_their_topology(std::uint32_t first,
                                                                     std::uint32_t last) {
    const std::vector<double> isovalues = near_critical_isovalues();
    for (std::uint32_t seed = first; seed <= last; ++seed) {
        const TieField f = integer_field(5 + int(seed), 2, 0, seed);
        const Volume padded_field = padded(f.volume.view(), 0.0);
        for (std::size_t i = 0; i < isovalues.size(); ++i) {
            const double iso = isovalues[i];
            const PlacementMode placement =
                (i + seed) % 2 ? PlacementMode::Diagonal : PlacementMode::Projected;
            char label[96];
            std::snprintf(label, sizeof label, " iso %.17g %s", iso,
                          placement == PlacementMode::Diagonal ? "diagonal" : "projected");
            SCOPED_TRACE(f.name + label);
            const DualContourResult r = dual_contour(
                f.volume.view(),
                {.isovalue = iso, .placement = placement, .close_boundary = true});
            const CellGraphTopology ref = cell_graph_topology(padded_field.view(), iso);
            expect_clean_closed(r.mesh);
            EXPECT_EQ(euler_characteristic(r.mesh), ref.euler);
            EXPECT_EQ(long(connected_components(r.mesh)), ref.components);
            expect_exact_or_tie_perturbed(padded_field.view(), iso, r);
            EXPECT_EQ(r.stats.shallow_tie_vertices, 0u);
            if (::testing::Test::HasFailure()) return;
        }
    }
}

}  // namespace isoray::test
