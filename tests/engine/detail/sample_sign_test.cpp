// The sweeps' sign test in the sample type against the definition
// double(v) ≥ iso, for every sample type, at and around representable
// values and outside each type's range.
#include "engine/detail/sample_sign.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

namespace isoray::detail {
namespace {

template <class T>
std::vector<T> probe_samples(std::mt19937_64& rng) {
    using L = std::numeric_limits<T>;
    std::vector<T> out = {L::lowest(), L::max(), T(0), T(1)};
    if constexpr (std::is_floating_point_v<T>) {
        out.push_back(-T(0));
        out.push_back(L::denorm_min());
        out.push_back(-L::denorm_min());
        std::uniform_real_distribution<double> d(-1000.0, 1000.0);
        for (int i = 0; i < 200; ++i) out.push_back(T(d(rng)));
    } else {
        std::uniform_int_distribution<long long> d((long long)L::min(),
                                                   (long long)L::max());
        for (int i = 0; i < 200; ++i) out.push_back(T(d(rng)));
    }
    return out;
}

template <class T>
void check_type() {
    std::mt19937_64 rng(11);
    const std::vector<T> samples = probe_samples<T>(rng);
    std::vector<double> isos = {0.0, -0.0, 0.5, -0.5, 1e300, -1e300,
                                double(std::numeric_limits<T>::max()) + 1.0,
                                double(std::numeric_limits<T>::lowest()) - 1.0};
    // Each sample as an isovalue and its two double neighbours (just above
    // a float is not a float: the threshold must step up).
    for (T v : samples) {
        const double x = double(v);
        isos.push_back(x);
        isos.push_back(std::nextafter(x, 1e308));
        isos.push_back(std::nextafter(x, -1e308));
        isos.push_back(x + 0.5);
    }
    int positives = 0, negatives = 0;
    for (double iso : isos) {
        const SampleSign<T> sign(iso);
        for (T v : samples) {
            const bool expected = double(v) >= iso;
            ASSERT_EQ(sign(v), expected) << double(v) << " vs iso " << iso;
            ++(expected ? positives : negatives);
        }
    }
    EXPECT_GT(positives, 1000);
    EXPECT_GT(negatives, 1000);
}

// sign_word's packed bits against the one-sample test: every n ≤ 64, every
// offset into a row of probe samples (ties to the isovalue included), each
// sample's own value as the isovalue.
template <class T>
void check_word() {
    std::mt19937_64 rng(5);
    std::vector<T> samples = probe_samples<T>(rng);
    std::shuffle(samples.begin(), samples.end(), rng);
    int words = 0;
    for (std::size_t t = 0; t < 12; ++t) {
        const SampleSign<T> sign(double(samples[t]));
        for (std::size_t at = 0; at + 64 <= samples.size(); at += 7)
            for (int n = 1; n <= 64; ++n) {
                const std::uint64_t w = sign_word(samples.data() + at, n, sign);
                for (int b = 0; b < 64; ++b) {
                    const bool expected = b < n && sign(samples[at + std::size_t(b)]);
                    ASSERT_EQ((w >> b & 1) != 0, expected)
                        << "n " << n << " bit " << b << " at " << at;
                }
                words += w != 0 && ~w != 0;
            }
    }
    EXPECT_GT(words, 1000);  // words of mixed signs were tested
}

TEST(SampleSign, PackedWordEqualsTheSampleTestBitForBit) {
    check_word<std::uint8_t>();
    check_word<std::int8_t>();
    check_word<std::uint16_t>();
    check_word<std::int16_t>();
    check_word<std::uint32_t>();
    check_word<std::int32_t>();
    check_word<float>();
    check_word<double>();
}

TEST(SampleSign, EqualsTheDoubleComparisonForEverySampleType) {
    check_type<std::uint8_t>();
    check_type<std::int8_t>();
    check_type<std::uint16_t>();
    check_type<std::int16_t>();
    check_type<std::uint32_t>();
    check_type<std::int32_t>();
    check_type<float>();
    check_type<double>();
}

}  // namespace
}  // namespace isoray::detail
