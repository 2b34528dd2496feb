#pragma once
//! \file
//! \brief Runs classify_cell and the lattice oracle on many random cells and
//! compares regions, corner partition, components (as region pairs, hence
//! also which cut edges each touches) and the centre's region.

#include <gtest/gtest.h>

#include <cstdlib>
#include <random>
#include <sstream>
#include <string>

#include "engine/cell/classify_cell.h"
#include "tests/support/random_cells.h"
#include "tests/support/trilinear_oracle.h"

namespace isoray::testing {

struct OracleAgreement {
    long long cells = 0;
    long long compared = 0;
    long long agreed = 0;
    long long skipped = 0;    //!< saddle within the oracle's band
    long long artefacts = 0;  //!< lattice region without a corner
    std::array<long long, kConfigurationCount> per_configuration{};
    std::array<bool, 256> sign_case_seen{};
    std::string first_failures;
};

//! Number of cells: the ISORAY_ORACLE_CELLS environment variable if set
//! (sanitizer runs use it to shrink the workload), else `fallback`.
inline long long oracle_cell_count(long long fallback) {
    if (const char* s = std::getenv("ISORAY_ORACLE_CELLS")) return std::atoll(s);
    return fallback;
}

inline std::string describe(const CellValues& t) {
    std::ostringstream s;
    s.precision(17);
    s << "T = {";
    for (int k = 0; k < 8; ++k) s << t[k] << (k < 7 ? ", " : "}");
    return s.str();
}

//! Compares one cell; returns an empty string on agreement.
inline std::string compare_with_oracle(const CellValues& t, const CellTopology& topo,
                                       const oracle::OracleResult& r) {
    std::ostringstream why;
    const int regions = r.positive_regions + r.negative_regions;
    if (topo.region_count != regions)
        why << "regions " << int(topo.region_count) << " vs oracle " << regions << "; ";
    for (int a = 0; a < 8; ++a)
        for (int b = a + 1; b < 8; ++b)
            if ((topo.corner_region[a] == topo.corner_region[b]) !=
                (r.corner_region[a] == r.corner_region[b]))
                why << "corners " << a << "," << b << " grouped differently; ";
    if (topo.component_count != r.component_count)
        why << "components " << int(topo.component_count) << " vs oracle "
            << r.component_count << "; ";
    if (why.str().empty()) {
        std::array<int, 16> corner_of{};
        corner_of.fill(-1);
        for (int c = 7; c >= 0; --c) corner_of[r.corner_region[c]] = c;
        for (int a = 0; a < 16; ++a)
            for (int b = a + 1; b < 16; ++b) {
                if (!(r.adjacent[a] >> b & 1)) continue;
                const int ra = topo.corner_region[corner_of[a]];
                const int rb = topo.corner_region[corner_of[b]];
                bool found = false;
                for (int c = 0; c < topo.component_count; ++c) {
                    const auto& comp = topo.components[c];
                    found |= (comp.positive_region == ra && comp.negative_region == rb) ||
                             (comp.positive_region == rb && comp.negative_region == ra);
                }
                if (!found) why << "oracle component between regions " << ra << "," << rb
                                << " missing; ";
            }
        const double scale = value_scale(t);
        if (r.centre_region >= 0 && std::abs(topo.centre_value) > 1e-2 * scale &&
            topo.centre_region != topo.corner_region[corner_of[r.centre_region]])
            why << "centre region differs; ";
    }
    if (!why.str().empty())
        why << describe(t) << " configuration " << topo.configuration_name();
    return why.str();
}

inline OracleAgreement run_oracle_agreement(long long cells, std::uint64_t seed,
                                            const oracle::OracleParams& params = {}) {
    OracleAgreement out;
    std::mt19937_64 rng(seed);
    oracle::TrilinearOracle oracle(params);
    int failures = 0;
    for (long long i = 0; i < cells; ++i) {
        const CellValues t = random_cell(rng, i);
        CellCorners cell;
        cell.value = t;
        const CellTopology topo = classify_cell(cell);
        ++out.cells;
        const oracle::OracleResult r = oracle.run(t);
        if (r.is_skipped) {
            ++out.skipped;
            continue;
        }
        if (r.is_artefact) {
            ++out.artefacts;
            continue;
        }
        ++out.compared;
        out.sign_case_seen[topo.sign_case] = true;
        const std::string why = compare_with_oracle(t, topo, r);
        if (why.empty()) {
            ++out.agreed;
            ++out.per_configuration[topo.configuration];
        } else if (failures++ < 5) {
            out.first_failures += why + "\n";
        }
    }
    return out;
}

//! classify_cell against the oracle on `cells` random cells of `seed`: no
//! disagreement, no lattice artefact, under half the cells skipped, and
//! (from 4096 cells on, 16 of each sign case) every sign case compared.
inline OracleAgreement expect_agreement_with_the_lattice(long long cells, std::uint64_t seed) {
    const OracleAgreement a = run_oracle_agreement(cells, seed);
    EXPECT_EQ(a.agreed, a.compared) << a.first_failures;
    EXPECT_EQ(a.artefacts, 0);
    EXPECT_LT(a.skipped, a.cells / 2);
    if (cells >= 4096) {
        int seen = 0;
        for (bool b : a.sign_case_seen) seen += b;
        EXPECT_EQ(seen, 256);
    }
    ::testing::Test::RecordProperty("compared", std::to_string(a.compared));
    ::testing::Test::RecordProperty("skipped", std::to_string(a.skipped));
    return a;
}

}  // namespace isoray::testing
