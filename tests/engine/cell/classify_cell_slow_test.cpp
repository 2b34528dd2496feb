// The 20 000- and 200 000-cell oracle comparisons (label `slow`):
// classify_cell against the independent 65³ lattice reference over all 256
// sign cases.
#include <gtest/gtest.h>

#include "tests/support/oracle_agreement.h"

namespace isoray {
namespace {

// classify_cell_test's seed on 20 000 cells.
TEST(ClassifyCellOracle, TwentyThousandRandomCellsMatchTheLattice) {
    testing::expect_agreement_with_the_lattice(testing::oracle_cell_count(20000), 31);
}

TEST(ClassifyCellOracle, TwoHundredThousandRandomCellsMatchTheLattice) {
    const long long cells = testing::oracle_cell_count(200000);
    const testing::OracleAgreement a = testing::run_oracle_agreement(cells, 1234);
    EXPECT_EQ(a.agreed, a.compared) << a.first_failures;
    EXPECT_EQ(a.artefacts, 0);
    int seen = 0;
    for (bool b : a.sign_case_seen) seen += b;
    if (cells >= 20000) {
        EXPECT_EQ(seen, 256);
    }
    int configurations = 0;
    for (long long c : a.per_configuration) configurations += c > 0;
    RecordProperty("cells", std::to_string(a.cells));
    RecordProperty("compared", std::to_string(a.compared));
    RecordProperty("agreed", std::to_string(a.agreed));
    RecordProperty("skipped", std::to_string(a.skipped));
    RecordProperty("configurations_compared", std::to_string(configurations));
    for (int c = 0; c < kConfigurationCount; ++c)
        RecordProperty(std::string("agreed_") + std::string(kConfigurations[c].name),
                       std::to_string(a.per_configuration[c]));
}

}  // namespace
}  // namespace isoray
