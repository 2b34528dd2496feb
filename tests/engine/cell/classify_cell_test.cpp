// Cell topology: the generated symmetry tables, the 31-configuration census,
// agreement with the independent lattice oracle, loop/component invariants,
// shared-face consistency and the tie (degeneracy) policy.
#include "engine/cell/classify_cell.h"

#include <gtest/gtest.h>

#include <array>
#include <bit>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <tuple>

#include "engine/cell/configuration_table.h"
#include "engine/uniform/plan_cell_vertices.h"
#include "tests/support/oracle_agreement.h"
#include "tests/support/random_cells.h"
#include "tests/support/trilinear_oracle.h"

namespace isoray {
namespace {

CellTopology classify(const CellValues& t) {
    CellCorners c;
    c.value = t;
    return classify_cell(c);
}

CellValues transformed(const CellValues& t, const CubeSymmetry& s, bool negate) {
    CellValues out{};
    for (int k = 0; k < 8; ++k) out[s.corner[k]] = negate ? -t[k] : t[k];
    return out;
}

// ---------------------------------------------------------------------------
// Generated tables.

TEST(ConfigurationTable, SymmetryGroupIsTheFull48ElementCubeGroup) {
    const auto& g = cube_symmetries();
    std::set<std::array<std::uint8_t, 8>> distinct;
    int rotations = 0;
    for (const auto& s : g) {
        distinct.insert(s.corner);
        rotations += s.is_rotation;
        // Isometries keep edges edges.
        for (const auto& e : cube::kEdgeCorners)
            EXPECT_GE(cube::edge_between(s.corner[e[0]], s.corner[e[1]]), 0);
    }
    EXPECT_EQ(distinct.size(), 48u);
    EXPECT_EQ(rotations, 24);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(g[0].corner[k], k);
    // Closed under composition, rotations a subgroup.
    for (const auto& a : g)
        for (const auto& b : g) {
            std::array<std::uint8_t, 8> ab{};
            for (int k = 0; k < 8; ++k) ab[k] = a.corner[b.corner[k]];
            ASSERT_TRUE(distinct.count(ab));
        }
}

TEST(ConfigurationTable, ClassSizesMatchTheClassicCounts) {
    // Orbit sizes under 24 rotations + complement (Lorensen & Cline's 15
    // cases), counted by hand from the representatives' stabilisers:
    // e.g. case 1 = 8 corners × 2 signs = 16, case 13 = 2 alternating sets.
    const std::array<int, 15> expected = {2, 16, 24, 24, 8, 48, 48, 16,
                                          6, 8,  6,  12, 24, 2, 12};
    std::array<int, 15> count{};
    std::array<int, 14> full{};
    for (int c = 0; c < 256; ++c) {
        ++count[sign_case_class(cube::SignCase(c)).mc_case];
        ++full[sign_case_class(cube::SignCase(c)).sign_class];
    }
    EXPECT_EQ(count, expected);
    for (int k = 0; k < 14; ++k)
        EXPECT_EQ(full[k], expected[k] + (k == 11 ? expected[14] : 0)) << k;
    for (int r = 0; r < 15; ++r)
        EXPECT_EQ(sign_case_class(mc_case_representatives()[r]).mc_case, r);
}

TEST(ConfigurationTable, ClassesAreInvariantUnderSymmetriesAndComplement) {
    for (int c = 0; c < 256; ++c) {
        const auto& k = sign_case_class(cube::SignCase(c));
        EXPECT_EQ(sign_case_class(complement(cube::SignCase(c))).sign_class,
                  k.sign_class);
        for (const auto& s : cube_symmetries()) {
            const auto& image = sign_case_class(apply(s, cube::SignCase(c)));
            EXPECT_EQ(image.sign_class, k.sign_class);
            if (s.is_rotation) {
                EXPECT_EQ(image.mc_case, k.mc_case);
            }
        }
    }
    // 11 and 14 are mirror images, distinct under rotations only.
    EXPECT_EQ(sign_case_class(mc_case_representatives()[14]).sign_class, 11);
}

TEST(ConfigurationTable, AmbiguousFaceCountsMatchThePaper) {
    // The MC classes: 0 ambiguous faces for classes 1,2,4,5,8,9,11; 1 for 3,6;
    // 2 for 10,12; 3 for 7; 6 for 13.
    const std::map<int, int> expected = {{0, 0}, {1, 0}, {2, 0},  {3, 1},  {4, 0},
                                         {5, 0}, {6, 1}, {7, 3},  {8, 0},  {9, 0},
                                         {10, 2}, {11, 0}, {12, 2}, {13, 6}};
    for (int c = 0; c < 256; ++c) {
        CellValues t;
        for (int k = 0; k < 8; ++k) t[k] = (c >> k & 1) ? 1.0 : -1.0;
        const CellTopology topo = classify(t);
        EXPECT_EQ(std::popcount(unsigned(topo.ambiguous_faces)),
                  expected.at(topo.sign_class))
            << c;
    }
}

TEST(ConfigurationTable, ThirtyOneDistinctNamesCoverTheFourteenClasses) {
    std::set<std::string_view> names;
    std::set<int> classes;
    for (const auto& c : kConfigurations) {
        names.insert(c.name);
        classes.insert(c.sign_class);
        EXPECT_EQ(configuration_index(c.name) >= 0, true);
    }
    EXPECT_EQ(names.size(), 31u);
    EXPECT_EQ(classes.size(), 14u);
}

// ---------------------------------------------------------------------------
// Census: one constructed representative per configuration (integer T, found
// by search and confirmed by the lattice oracle below), and its 96 images.

struct Representative {
    std::string_view name;
    CellValues t;
};

// clang-format off
const Representative kRepresentatives[] = {
    {"0", {-2, -7, -4, -7, -1, -3, -9, -7}},       //
    {"1", {5, -8, -3, -1, -8, -4, -3, -3}},        //
    {"2", {4, 1, -8, -9, -3, -9, -7, -8}},         //
    {"3.1", {4, -5, 2, -9, -7, -3, -1, -3}},       //
    {"3.2", {4, -5, 4, -1, -1, -6, -4, -8}},       //
    {"4.1.1", {6, -1, -4, -1, -9, -3, 2, -5}},     //
    {"4.1.2", {8, -2, -6, -1, -2, -3, 7, -1}},     //
    {"5", {9, 6, 4, -4, -6, -3, -1, -4}},          //
    {"6.1.1", {3, 1, -5, -2, -4, -6, 9, -4}},      //
    {"6.1.2", {8, 1, -3, -2, -1, -2, 4, -3}},      //
    {"6.2", {7, 7, -2, -3, -8, -9, 7, -6}},        //
    {"7.1", {3, -9, 4, -6, -5, 9, -6, -7}},        //
    {"7.2", {2, -3, 1, -8, -4, 7, -4, -7}},        //
    {"7.3", {8, -3, 9, -2, -7, 2, -4, -6}},        //
    {"7.4.1", {6, -2, 5, -8, -8, 5, -9, -5}},      //
    {"7.4.2", {8, -7, 9, -9, -7, 7, -7, -4}},      //
    {"8", {9, 3, 8, 2, -3, -2, -3, -6}},           //
    {"9", {7, 4, -9, 3, 8, -9, -2, -6}},           //
    {"10.1.1", {5, 2, -8, -6, -7, -4, 3, 2}},      //
    {"10.1.2", {3, 2, -1, -5, -1, -4, 3, 2}},      //
    {"10.2", {5, 3, -5, -3, -3, -6, 1, 9}},        //
    {"11", {3, 7, 4, -2, -9, -4, 4, -1}},          //
    {"12.1.1", {8, 6, 7, -7, -5, -8, -1, 5}},      //
    {"12.1.2", {1, 8, 2, -4, -4, -5, -5, 8}},      //
    {"12.2", {2, 4, 8, -1, -5, -4, -1, 1}},        //
    {"13.1", {1, -7, 5, -5, -7, 8, -7, 3}},        //
    {"13.2", {8, -1, 2, -4, -3, 8, -8, 6}},        //
    {"13.3", {8, -3, 2, -4, -4, 5, -7, 6}},        //
    {"13.4", {9, -8, 5, -2, -3, 4, -3, 1}},        //
    {"13.5.1", {9, -9, 8, -1, -6, 3, -5, 8}},      //
    {"13.5.2", {7, -1, 8, -9, -8, 7, -7, 7}},      //
};
// clang-format on

TEST(ClassifyCellCensus, EachRepresentativeHasItsConfigurationAndOracleTopology) {
    oracle::TrilinearOracle oracle;
    std::set<std::string_view> covered;
    for (const auto& rep : kRepresentatives) {
        SCOPED_TRACE(std::string(rep.name));
        const CellTopology topo = classify(rep.t);
        const auto& info = kConfigurations[topo.configuration];
        EXPECT_EQ(topo.configuration_name(), rep.name);
        EXPECT_EQ(topo.component_count, info.components);
        EXPECT_EQ(topo.is_tunnel(), info.is_tunnel);
        EXPECT_FALSE(topo.is_unexpected_pattern);
        const oracle::OracleResult r = oracle.run(rep.t);
        ASSERT_FALSE(r.is_skipped);
        ASSERT_FALSE(r.is_artefact);
        EXPECT_EQ(testing::compare_with_oracle(rep.t, topo, r), "");
        covered.insert(rep.name);
    }
    EXPECT_EQ(covered.size(), std::size_t(kConfigurationCount));
}

TEST(ClassifyCellCensus, NamesAreInvariantUnderAll48SymmetriesAndComplement) {
    oracle::TrilinearOracle oracle;
    for (const auto& rep : kRepresentatives) {
        for (const auto& s : cube_symmetries())
            for (bool negate : {false, true}) {
                const CellValues t = transformed(rep.t, s, negate);
                const CellTopology topo = classify(t);
                ASSERT_EQ(topo.configuration_name(), rep.name)
                    << testing::describe(t) << (negate ? " complemented" : "");
                const oracle::OracleResult r = oracle.run(t);
                if (!r.is_skipped && !r.is_artefact) {
                    EXPECT_EQ(testing::compare_with_oracle(t, topo, r), "");
                }
            }
    }
}

// 13.4 is one disk bounded by a single 12-edge loop through every edge —
// derived from the face pairings, not the "several loops" that lattice
// experiments suggest.
TEST(ClassifyCellCensus, TunnelComponentsHaveTwoLoopsAnd13Point4IsOneTwelveEdgeLoop) {
    for (const auto& rep : kRepresentatives) {
        const CellTopology topo = classify(rep.t);
        if (topo.is_tunnel()) {
            int tubes = 0;
            for (int c = 0; c < topo.component_count; ++c)
                tubes += topo.components[c].loop_count == 2;
            EXPECT_EQ(tubes, 1) << rep.name;
        }
        if (rep.name == "13.4") {
            ASSERT_EQ(topo.component_count, 1);
            ASSERT_EQ(topo.loop_count, 1);
            EXPECT_EQ(topo.loops[0].edge_count, 12);
        }
    }
}

TEST(ClassifyCellCensus, RandomSweepReachesAll31Configurations) {
    std::mt19937_64 rng(21);
    std::array<long long, kConfigurationCount> count{};
    for (long long i = 0; i < 200000; ++i) ++count[classify(testing::random_cell(rng, i)).configuration];
    for (int c = 0; c < kConfigurationCount; ++c) {
        EXPECT_GT(count[c], 0) << kConfigurations[c].name;
        RecordProperty(std::string("count_") + std::string(kConfigurations[c].name),
                       std::to_string(count[c]));
    }
}

// ---------------------------------------------------------------------------
// Oracle agreement on 16 cells of each sign case (the 20 000- and
// 200 000-cell runs are in classify_cell_slow_test).

TEST(ClassifyCellOracle, RandomCellsOfEverySignCaseMatchTheLattice) {
    testing::expect_agreement_with_the_lattice(testing::oracle_cell_count(4096), 31);
}

// ---------------------------------------------------------------------------
// Structural invariants of regions, components and loops.

void expect_consistent(const CellTopology& topo, const CellValues& t) {
    SCOPED_TRACE(testing::describe(t));
    // A tree of regions: components = regions − 1 (P6 of docs/method.md).
    if (topo.region_count > 0) {
        EXPECT_EQ(topo.component_count + 1, topo.region_count);
    }
    int loop_edges = 0;
    for (int l = 0; l < topo.loop_count; ++l) {
        const CellLoop& loop = topo.loops[l];
        EXPECT_GE(loop.edge_count, 3);
        loop_edges += loop.edge_count;
        for (int i = 0; i < loop.edge_count; ++i) {
            const int e = loop.edges[i], next = loop.edges[(i + 1) % loop.edge_count];
            const int f = loop.faces[i];
            const auto fe = cube::face_edges(f);
            EXPECT_NE(std::find(fe.begin(), fe.end(), e), fe.end());
            EXPECT_NE(std::find(fe.begin(), fe.end(), next), fe.end());
            EXPECT_EQ(topo.edge_component[e], loop.component);
            EXPECT_EQ(topo.edge_loop[e], l);
        }
    }
    EXPECT_EQ(loop_edges, std::popcount(unsigned(topo.cut_edges)));
    int component_loops = 0;
    for (int c = 0; c < topo.component_count; ++c) {
        const CellComponent& comp = topo.components[c];
        EXPECT_GE(comp.loop_count, 1);
        component_loops += comp.loop_count;
        EXPECT_TRUE(topo.positive_region_mask >> comp.positive_region & 1);
        EXPECT_FALSE(topo.positive_region_mask >> comp.negative_region & 1);
        EXPECT_NE(comp.edge_mask, 0);
    }
    EXPECT_EQ(component_loops, topo.loop_count);
    for (int e = 0; e < 12; ++e) {
        const bool cut = (t[cube::kEdgeCorners[e][0]] >= 0) != (t[cube::kEdgeCorners[e][1]] >= 0);
        EXPECT_EQ(bool(topo.cut_edges >> e & 1), cut);
        EXPECT_EQ(topo.edge_component[e] >= 0, cut);
    }
    EXPECT_GE(topo.centre_region, 0);
    EXPECT_EQ(bool(topo.positive_region_mask >> topo.centre_region & 1),
              topo.centre_value >= 0);
}

// Hand count of the sign cases whose topology the signs decide (one
// edge-connected group per sign, no ambiguous face): k = 1 corner (8) and its
// complements (8); k = 2 an edge (12, complements 12); k = 3 an L on a face
// (24, complements 24); k = 4 a face (6), a corner with its three neighbours
// (8) or a non-planar path of three edges (24) — 38, closed under complement.
TEST(ClassifyCellSignTemplates, SignDeterminedCasesAreTheHandCounted126) {
    std::array<int, 9> by_positive{};
    for (int sc = 0; sc < 256; ++sc)
        if (sign_determines_topology(cube::SignCase(sc)) && sc != 0 && sc != 255)
            ++by_positive[std::size_t(std::popcount(unsigned(sc)))];
    const std::array<int, 9> expected{0, 8, 12, 24, 38, 24, 12, 8, 0};
    EXPECT_EQ(by_positive, expected);
}

// The template path must give, for any values of such a case, what the
// topology of those values is: one disk between two regions, the same loop,
// and the centre's region from its own sign. Magnitudes span 1e-12..1, with
// some corners at 1e-300 (near-ties).
TEST(ClassifyCellSignTemplates, TopologyOfSignDeterminedCasesIsValueIndependent) {
    std::mt19937_64 rng(91);
    std::uniform_real_distribution<double> mag(1e-12, 1.0);
    std::uniform_int_distribution<int> tiny(0, 9);
    int cases = 0;
    for (int sc = 1; sc < 255; ++sc) {
        if (!sign_determines_topology(cube::SignCase(sc))) continue;
        ++cases;
        std::optional<CellTopology> first;
        for (int n = 0; n < 300; ++n) {
            CellValues t{};
            for (int k = 0; k < 8; ++k) {
                const double m = tiny(rng) == 0 ? 1e-300 : mag(rng);
                t[std::size_t(k)] = ((sc >> k) & 1) ? m : -m;
            }
            const CellTopology topo = classify(t);
            ASSERT_EQ(topo.sign_case, sc);
            ASSERT_EQ(topo.component_count, 1);
            ASSERT_EQ(topo.region_count, 2);
            ASSERT_EQ(topo.loop_count, 1);
            ASSERT_FALSE(topo.is_tunnel());
            // region_at may report -1 only where rounding hides the sign.
            if (topo.centre_region >= 0) {
                EXPECT_EQ(bool(topo.positive_region_mask >> topo.centre_region & 1),
                          topo.centre_value >= 0.0)
                    << testing::describe(t);
            }
            if (!first) {
                first = topo;
                continue;
            }
            EXPECT_EQ(topo.corner_region, first->corner_region);
            EXPECT_EQ(topo.loops[0].edges, first->loops[0].edges);
            EXPECT_EQ(topo.loops[0].faces, first->loops[0].faces);
            EXPECT_EQ(topo.configuration, first->configuration);
        }
    }
    EXPECT_EQ(cases, 126);
}

// The mesher copies one vertex plan per sign-determined case instead of
// planning every such cell: the plan of any values of the case must be the
// plan of its ±1 cell (the plan reads no centre value).
TEST(ClassifyCellSignTemplates, VertexPlanOfSignDeterminedCasesIsValueIndependent) {
    std::mt19937_64 rng(92);
    std::uniform_real_distribution<double> mag(1e-12, 1.0);
    int cases = 0;
    for (int sc = 1; sc < 255; ++sc) {
        if (!sign_determines_topology(cube::SignCase(sc))) continue;
        ++cases;
        CellValues unit{};
        for (int k = 0; k < 8; ++k) unit[std::size_t(k)] = ((sc >> k) & 1) ? 1.0 : -1.0;
        const CellVertexPlan expected = plan_cell_vertices(classify(unit));
        for (int n = 0; n < 100; ++n) {
            CellValues t{};
            for (int k = 0; k < 8; ++k) {
                const double m = mag(rng);
                t[std::size_t(k)] = ((sc >> k) & 1) ? m : -m;
            }
            const CellVertexPlan plan = plan_cell_vertices(classify(t));
            ASSERT_EQ(plan.vertex_count, expected.vertex_count);
            for (int v = 0; v < plan.vertex_count; ++v) {
                const auto& a = plan.vertices[std::size_t(v)];
                const auto& b = expected.vertices[std::size_t(v)];
                EXPECT_EQ(a.role, b.role);
                EXPECT_EQ(a.component, b.component);
                EXPECT_EQ(a.edge, b.edge);
            }
            EXPECT_EQ(plan.edge_vertex, expected.edge_vertex);
            EXPECT_EQ(plan.triangle_count, expected.triangle_count);
            EXPECT_EQ(plan.split_components, expected.split_components);
            EXPECT_EQ(plan.inconsistent_loops, expected.inconsistent_loops);
        }
    }
    EXPECT_EQ(cases, 126);
}

// One CellTopology reused over a stream of cells (as dual_contour does),
// sign-determined and general ones mixed, equals a fresh classification of
// each: every field is rewritten.
TEST(ClassifyCell, InPlaceIntoAReusedTopologyEqualsAFreshOne) {
    std::mt19937_64 rng(93);
    CellTopology reused;
    int templated = 0, general = 0;
    for (long long n = 0; n < 20000; ++n) {
        CellCorners cell;
        cell.value = testing::random_cell(rng, n);
        const CellTopology fresh = classify_cell(cell);
        classify_cell(cell, reused);
        ++(sign_determines_topology(fresh.sign_case) ? templated : general);
        ASSERT_EQ(reused.sign_case, fresh.sign_case);
        EXPECT_EQ(reused.mc_case, fresh.mc_case);
        EXPECT_EQ(reused.sign_class, fresh.sign_class);
        EXPECT_EQ(reused.configuration, fresh.configuration);
        EXPECT_EQ(reused.ambiguous_faces, fresh.ambiguous_faces);
        EXPECT_EQ(reused.faces_joining_positive, fresh.faces_joining_positive);
        EXPECT_EQ(reused.body_saddle_count, fresh.body_saddle_count);
        for (int b = 0; b < 2; ++b) {
            EXPECT_EQ(reused.body_saddles[b].position, fresh.body_saddles[b].position);
            EXPECT_EQ(reused.body_saddles[b].value, fresh.body_saddles[b].value);
            EXPECT_EQ(reused.body_saddles[b].joins, fresh.body_saddles[b].joins);
        }
        EXPECT_EQ(reused.is_tunnel(), fresh.is_tunnel());
        EXPECT_EQ(reused.is_interior_unresolved, fresh.is_interior_unresolved);
        EXPECT_EQ(reused.region_count, fresh.region_count);
        EXPECT_EQ(reused.corner_region, fresh.corner_region);
        EXPECT_EQ(reused.positive_region_mask, fresh.positive_region_mask);
        EXPECT_EQ(reused.centre_value, fresh.centre_value);
        EXPECT_EQ(reused.centre_region, fresh.centre_region);
        ASSERT_EQ(reused.component_count, fresh.component_count);
        for (int c = 0; c < fresh.component_count; ++c) {
            EXPECT_EQ(reused.components[c].positive_region, fresh.components[c].positive_region);
            EXPECT_EQ(reused.components[c].negative_region, fresh.components[c].negative_region);
            EXPECT_EQ(reused.components[c].loops, fresh.components[c].loops);
            EXPECT_EQ(reused.components[c].edge_mask, fresh.components[c].edge_mask);
        }
        ASSERT_EQ(reused.loop_count, fresh.loop_count);
        for (int l = 0; l < fresh.loop_count; ++l) {
            EXPECT_EQ(reused.loops[l].component, fresh.loops[l].component);
            EXPECT_EQ(reused.loops[l].edges, fresh.loops[l].edges);
            EXPECT_EQ(reused.loops[l].faces, fresh.loops[l].faces);
        }
        EXPECT_EQ(reused.cut_edges, fresh.cut_edges);
        EXPECT_EQ(reused.edge_component, fresh.edge_component);
        EXPECT_EQ(reused.edge_loop, fresh.edge_loop);
        // The centre's region by the general rule, against the shortcut.
        EXPECT_EQ(reused.centre_region,
                  region_at(fresh, relative_values(cell),
                            Eigen::Vector3d(0.5, 0.5, 0.5)));
    }
    EXPECT_GT(templated, 2000);
    EXPECT_GT(general, 2000);
}

TEST(ClassifyCell, RegionsComponentsAndLoopsAreConsistent) {
    std::mt19937_64 rng(41);
    for (long long i = 0; i < 50000; ++i) {
        const CellValues t = testing::random_cell(rng, i);
        expect_consistent(classify(t), t);
    }
}

TEST(ClassifyCell, RegionAtCornersIsTheCornerRegion) {
    std::mt19937_64 rng(42);
    for (long long i = 0; i < 5000; ++i) {
        const CellValues t = testing::random_cell(rng, i);
        const CellTopology topo = classify(t);
        for (int k = 0; k < 8; ++k)
            EXPECT_EQ(region_at(topo, t, corner_position(k)), topo.corner_region[k]);
    }
}

// region_at inside the cell against the lattice flood fill: at lattice
// samples whose value is clearly off iso, the region is the oracle's label.
// Cells whose oracle regions differ from the classification (or that the
// oracle skips) are left to the oracle-agreement tests. Two-region cells
// (decided by the point's sign alone) and cells with more regions (the
// slice walk) must both be exercised.
TEST(ClassifyCell, RegionAtInteriorPointsIsTheLatticeRegion) {
    std::mt19937_64 rng(43);
    oracle::TrilinearOracle lattice({.n = 16, .band = 1e-2});
    std::array<long long, 2> compared{};  // [two regions, more]
    for (long long i = 0; i < 4000; ++i) {
        const CellValues t = testing::random_cell(rng, i);
        const CellTopology topo = classify(t);
        if (topo.region_count < 2) continue;
        const oracle::OracleResult r = lattice.run(t);
        if (r.is_skipped || r.is_artefact) continue;
        bool same_regions = true;
        for (int c = 0; c < 8; ++c)
            same_regions &= r.corner_region[std::size_t(c)] == topo.corner_region[std::size_t(c)];
        if (!same_regions) continue;
        double scale = 0.0;
        for (double x : t) scale = std::max(scale, std::abs(x));
        for (int k = 0; k <= 16; k += 2)
            for (int j = 0; j <= 16; j += 2)
                for (int u = 0; u <= 16; u += 2) {
                    const Eigen::Vector3d p(u / 16.0, j / 16.0, k / 16.0);
                    if (std::abs(trilinear(t, p)) < 1e-9 * scale) continue;
                    ASSERT_EQ(region_at(topo, t, p), lattice.region_near(p.x(), p.y(), p.z()))
                        << testing::describe(t) << " at " << p.transpose();
                    ++compared[topo.region_count == 2 ? 0 : 1];
                }
    }
    EXPECT_GT(compared[0], 10000);
    EXPECT_GT(compared[1], 10000);
}

// Two cells sharing the face x = 1 / x = 0: same face decision and the same
// pairing of that face's cut edges into contour segments.
TEST(ClassifyCell, CellsSharingAFaceAgreeOnIt) {
    std::mt19937_64 rng(43);
    std::uniform_int_distribution<int> small(0, 4);
    std::uniform_real_distribution<double> real(-1.0, 1.0);
    for (int n = 0; n < 20000; ++n) {
        // A 2×1×1 block of samples: left cell corners x ∈ {0,1}, right x ∈ {1,2}.
        double s[3][2][2];
        for (auto& a : s)
            for (auto& b : a)
                for (double& c : b) c = n % 2 ? small(rng) - 2.0 : real(rng);
        CellCorners left, right;
        for (int k = 0; k < 8; ++k) {
            const auto& o = cube::kCornerOffset[k];
            left.value[k] = s[o[0]][o[1]][o[2]];
            right.value[k] = s[o[0] + 1][o[1]][o[2]];
        }
        const CellTopology a = classify_cell(left), b = classify_cell(right);
        constexpr int kLeftFace = 1, kRightFace = 0;  // x = 1 of left, x = 0 of right
        EXPECT_EQ(a.ambiguous_faces >> kLeftFace & 1, b.ambiguous_faces >> kRightFace & 1);
        EXPECT_EQ(a.faces_joining_positive >> kLeftFace & 1,
                  b.faces_joining_positive >> kRightFace & 1);
        // Segment pairs on the shared face, as pairs of local edge slots.
        const auto segments = [](const CellTopology& t, int face) {
            const auto fe = cube::face_edges(face);
            std::set<std::pair<int, int>> out;
            for (int l = 0; l < t.loop_count; ++l) {
                const CellLoop& loop = t.loops[l];
                for (int i = 0; i < loop.edge_count; ++i) {
                    if (loop.faces[i] != face) continue;
                    const int x = int(std::find(fe.begin(), fe.end(), loop.edges[i]) - fe.begin());
                    const int y = int(std::find(fe.begin(), fe.end(),
                                                loop.edges[(i + 1) % loop.edge_count]) - fe.begin());
                    out.insert({std::min(x, y), std::max(x, y)});
                }
            }
            return out;
        };
        EXPECT_EQ(segments(a, kLeftFace), segments(b, kRightFace));
    }
}

// ---------------------------------------------------------------------------
// Ties: value == iso is positive, i.e. iso → iso − 0⁺. A tied cell must
// classify exactly as the same cell with every T raised by a tiny δ > 0.

void expect_same_topology(const CellTopology& a, const CellTopology& b) {
    EXPECT_EQ(a.sign_case, b.sign_case);
    EXPECT_EQ(a.ambiguous_faces, b.ambiguous_faces);
    EXPECT_EQ(a.faces_joining_positive, b.faces_joining_positive);
    EXPECT_EQ(a.corner_region, b.corner_region);
    EXPECT_EQ(a.component_count, b.component_count);
    EXPECT_EQ(a.loop_count, b.loop_count);
    EXPECT_EQ(a.edge_component, b.edge_component);
    EXPECT_EQ(a.configuration, b.configuration);
}

TEST(ClassifyCellTies, IntegerCellsAtIntegerIsoResolveAsIsoMinusEpsilon) {
    std::mt19937_64 rng(51);
    std::uniform_int_distribution<int> d(0, 4);
    int corner_ties = 0, face_ties = 0, flat_a7 = 0;
    for (int n = 0; n < 50000; ++n) {
        CellCorners c;
        for (double& x : c.value) x = d(rng);
        c.isovalue = 2.0;
        const CellTopology tied = classify_cell(c);
        CellCorners shifted = c;
        shifted.isovalue = 2.0 - 1e-7;
        const CellTopology perturbed = classify_cell(shifted);
        SCOPED_TRACE(testing::describe(relative_values(c)));
        expect_same_topology(tied, perturbed);
        expect_consistent(tied, relative_values(c));
        for (double x : c.value) corner_ties += x == 2.0;
        const CellValues t = relative_values(c);
        flat_a7 += trilinear_monomials(t).a[7] == 0.0;
        for (int f = 0; f < 6; ++f) {
            const auto& q = cube::kFaceCorners[f];
            face_ties += (tied.ambiguous_faces >> f & 1) &&
                         t[q[0]] * t[q[2]] == t[q[1]] * t[q[3]];
        }
    }
    EXPECT_GT(corner_ties, 10000);
    EXPECT_GT(face_ties, 100);
    EXPECT_GT(flat_a7, 100);
    RecordProperty("face_saddle_ties", std::to_string(face_ties));
    RecordProperty("a7_zero_cells", std::to_string(flat_a7));
}

// An isovalue one ulp beside a sample value (no sample equals it), or a
// subnormal or tiny isovalue above 0 (1e-300 to 1e-120), has the topology
// of one 1e-7 beside the same sample value on the same side: no critical
// value of a cell with corners in {0, 1, 2} lies strictly between (saddle
// values are algebraic numbers of small height, none within 1e-7 of an
// integer but the integers themselves). Cells whose body saddle is exactly
// 1 need the saddle snapped to the corners' value, not to iso (ulps of
// evaluation error would otherwise flip it).
TEST(ClassifyCellTies, OneUlpBesideASampleValueIsTheNearbyGenericTopology) {
    int body_saddles_at_samples = 0;
    for (int code = 0; code < 6561; ++code) {
        CellCorners c;
        for (int q = 0, r = code; q < 8; ++q, r /= 3) c.value[std::size_t(q)] = r % 3;
        // 1 ± one ulp, and the smallest subnormal above 0 (T = −5e-324 at
        // the zeros, which any fraction would round to 0).
        for (const auto& [base, side, gap] :
             {std::tuple{1.0, 1.0, 0.0}, std::tuple{1.0, -1.0, 0.0},
              std::tuple{0.0, 1.0, 0.0}, std::tuple{0.0, 1.0, 1e-300},
              std::tuple{0.0, 1.0, 1e-200}, std::tuple{0.0, 1.0, 1e-120}}) {
            CellCorners near = c, far = c;
            near.isovalue = gap > 0 ? base + side * gap : std::nextafter(base, base + side);
            far.isovalue = base + side * 1e-7;
            const CellTopology a = classify_cell(near), b = classify_cell(far);
            SCOPED_TRACE(testing::describe(relative_values(near)));
            expect_same_topology(a, b);
            EXPECT_GE(a.centre_region, 0);
            EXPECT_EQ(a.centre_region, b.centre_region);
            for (int i = 0; i < a.body_saddle_count; ++i)
                body_saddles_at_samples +=
                    a.body_saddles[std::size_t(i)].is_inside &&
                    std::abs(a.body_saddles[std::size_t(i)].value -
                             (base - near.isovalue)) < 1e-12;
            if (HasFailure()) return;
        }
    }
    // Not vacuous: some cells have a body saddle at a sample value.
    EXPECT_GT(body_saddles_at_samples, 0);
    RecordProperty("body_saddles_at_samples", std::to_string(body_saddles_at_samples));
}

TEST(ClassifyCellTies, HalfIntegerIsoHasNoTiesAndMatchesTheOracle) {
    std::mt19937_64 rng(52);
    std::uniform_int_distribution<int> d(0, 5);
    oracle::TrilinearOracle oracle;
    int compared = 0;
    for (int n = 0; n < 5000; ++n) {
        CellCorners c;
        for (double& x : c.value) x = d(rng);
        c.isovalue = 2.5;
        const CellTopology topo = classify_cell(c);
        const CellValues t = relative_values(c);
        expect_consistent(topo, t);
        const oracle::OracleResult r = oracle.run(t);
        if (r.is_skipped || r.is_artefact) continue;
        ++compared;
        EXPECT_EQ(testing::compare_with_oracle(t, topo, r), "");
    }
    EXPECT_GT(compared, 1000);
}

TEST(ClassifyCellTies, ExactFaceSaddleTieJoinsThePositivePair) {
    // z = 0 face (V0..V3) = 1, −1, 1, −1: saddle value exactly iso.
    const CellValues t = {1, -1, 1, -1, -1, -1, -1, -1};
    const CellTopology topo = classify(t);
    EXPECT_TRUE(topo.faces_joining_positive >> 4 & 1);
    EXPECT_EQ(topo.corner_region[0], topo.corner_region[2]);
    EXPECT_EQ(topo.configuration_name(), "3.2");
    // Its complement ties too and, by the same rule, joins the new positives.
    CellValues neg;
    for (int k = 0; k < 8; ++k) neg[k] = -t[k];
    const CellTopology c = classify(neg);
    EXPECT_EQ(c.corner_region[1], c.corner_region[3]);
}

TEST(ClassifyCellTies, AllCornersOnIsoIsOnePositiveRegion) {
    const CellTopology topo = classify(CellValues{});
    EXPECT_EQ(topo.sign_case, 0xFF);
    EXPECT_EQ(topo.region_count, 1);
    EXPECT_EQ(topo.component_count, 0);
    EXPECT_EQ(topo.configuration_name(), "0");
}

TEST(ClassifyCellTies, CentreOnTheSurfaceIsPositive) {
    // Mean exactly 0: centre counted positive.
    const CellValues t = {3, -1, -1, -1, -1, -1, 3, -1};
    const CellTopology topo = classify(t);
    EXPECT_EQ(topo.centre_value, 0.0);
    EXPECT_TRUE(topo.positive_region_mask >> topo.centre_region & 1);
}

TEST(ClassifyCellTies, QuadraticCellsWithA7ZeroAgreeWithTheOracle) {
    // a7 = 0 ⇔ f has no uvw term: sample a random quadratic (no cubic term)
    // field at the corners; all four diagonals are then quadratic.
    std::mt19937_64 rng(53);
    std::normal_distribution<double> g(0.0, 1.0);
    oracle::TrilinearOracle oracle;
    int compared = 0;
    for (int n = 0; n < 5000; ++n) {
        double a[7];
        for (double& x : a) x = g(rng);
        CellValues t;
        for (int k = 0; k < 8; ++k) {
            const auto& o = cube::kCornerOffset[k];
            const double u = o[0], v = o[1], w = o[2];
            t[k] = a[0] + a[1] * u + a[2] * v + a[3] * w + a[4] * u * v + a[5] * v * w +
                   a[6] * u * w;
        }
        // Exact a7 = 0 is not guaranteed by rounding; force it through T6.
        t[6] = t[2] + t[5] + t[7] - t[1] - t[3] - t[4] + t[0];
        if (trilinear_monomials(t).a[7] != 0.0) continue;
        const CellTopology topo = classify(t);
        expect_consistent(topo, t);
        const oracle::OracleResult r = oracle.run(t);
        if (r.is_skipped || r.is_artefact) continue;
        ++compared;
        EXPECT_EQ(testing::compare_with_oracle(t, topo, r), "");
    }
    // Random quadrics often put a saddle near iso; the oracle skips those.
    EXPECT_GT(compared, 500);
}

}  // namespace
}  // namespace isoray
