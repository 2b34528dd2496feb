#include "octree/parallel.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace isoray {
namespace {

TEST(Parallel, ForCoversEveryIndexExactlyOnce) {
    for (ExecutionPolicy p : {ExecutionPolicy::Sequential,
                              ExecutionPolicy::Parallel}) {
        std::vector<int> hits(100003, 0);
        parallel_for(p, hits.size(), 64, [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) ++hits[i];
        });
        for (int h : hits) ASSERT_EQ(h, 1);
    }
}

TEST(Parallel, ReduceIsBitIdenticalForAnyThreadCount) {
    // A floating-point sum whose value depends on association order.
    std::vector<double> x(200000);
    for (std::size_t i = 0; i < x.size(); ++i)
        x[i] = 1.0 / double(i + 1) * ((i % 3) ? 1e8 : 1e-8);
    auto sum = [&](ExecutionPolicy p) {
        return parallel_reduce(
            p, x.size(), 1000, 0.0,
            [&](std::size_t b, std::size_t e) {
                double s = 0;
                for (std::size_t i = b; i < e; ++i) s += x[i];
                return s;
            },
            [](double a, double b) { return a + b; });
    };
    const double seq = sum(ExecutionPolicy::Sequential);
    double one = 0, two = 0;
    {
        ThreadLimit limit(1);
        one = sum(ExecutionPolicy::Parallel);
    }
    {
        ThreadLimit limit(2);
        two = sum(ExecutionPolicy::Parallel);
    }
    EXPECT_EQ(seq, one);
    EXPECT_EQ(seq, two);
}

TEST(Parallel, SortOfDistinctKeysEqualsStdSortForAnyThreadCount) {
    // Distinct keys in a scrambled order, each carrying its original
    // position, so that a wrong or merely different order shows.
    struct Item {
        std::uint64_t key;
        std::size_t from;
    };
    std::vector<Item> items(300001);
    std::uint64_t k = 1;
    for (std::size_t i = 0; i < items.size(); ++i) {
        k = k * 6364136223846793005ull + 1442695040888963407ull;
        items[i] = {(k >> 20) * items.size() + i, i};  // distinct: + i
    }
    const auto less = [](const Item& a, const Item& b) { return a.key < b.key; };
    std::vector<Item> expected = items;
    std::sort(expected.begin(), expected.end(), less);
    for (int threads : {1, 2}) {
        for (ExecutionPolicy p : {ExecutionPolicy::Sequential,
                                  ExecutionPolicy::Parallel}) {
            const ThreadLimit limit(threads);
            std::vector<Item> got = items;
            parallel_sort(p, got.begin(), got.end(), less);
            ASSERT_EQ(got.size(), expected.size());
            for (std::size_t i = 0; i < got.size(); ++i) {
                ASSERT_EQ(got[i].key, expected[i].key);
                ASSERT_EQ(got[i].from, expected[i].from);
            }
        }
    }
}

TEST(Parallel, ExclusiveScanGivesOffsetsAndTotal) {
    std::vector<int> c = {3, 0, 2, 5};
    const int total = exclusive_scan(std::span<int>(c));
    EXPECT_EQ(total, 10);
    EXPECT_EQ(c, (std::vector<int>{0, 3, 3, 5}));
}

}  // namespace
}  // namespace isoray
