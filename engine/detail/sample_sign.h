#pragma once
//! \file
//! \brief The sign test "sample ≥ iso" in the sample's own type.
//!
//! The sweeps that find active cells compare every sample, so converting
//! each one to double first is a measurable share of the uniform mesher
//! (docs/performance.md, "Small costs behind code choices"). `threshold` is the least T whose double is
//! ≥ iso, so v ≥ threshold ⇔ double(v) ≥ iso exactly, for every T; `none`
//! when no T qualifies (an integer type and iso above its range).

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

namespace isoray::detail {

template <class T>
struct SampleSign {
    T threshold{};
    bool none = false;

    explicit SampleSign(double iso) {
        if constexpr (std::is_floating_point_v<T>) {
            // Nearest T (±inf beyond the range), stepped up if below iso.
            T t = T(iso);
            if (double(t) < iso)
                t = std::nextafter(t, std::numeric_limits<T>::infinity());
            threshold = t;
        } else {
            const double c = std::ceil(iso);
            if (c > double(std::numeric_limits<T>::max()))
                none = true;
            else
                threshold = c < double(std::numeric_limits<T>::min())
                                ? std::numeric_limits<T>::min()
                                : T(c);
        }
    }
    bool operator()(T v) const { return !none && v >= threshold; }
};

//! Bit b of the result: sign(row[b]), for b < n ≤ 64 (higher bits 0).
//! A full word compares into 0/1 bytes (a loop compilers vectorise) and
//! packs them eight at a time: in bytes · 0x0102040810204080 (bits 56 − 7j,
//! j < 8) byte k's bit times multiplier bit j lands on bit 56 + 8k − 7j.
//! These are distinct for distinct (k, j), so nothing carries, and only
//! j = k lands on bits 56–63: the top byte is the eight signs in order.
template <class T>
std::uint64_t sign_word(const T* row, int n, const SampleSign<T>& sign) {
    if (sign.none) return 0;
    const T threshold = sign.threshold;
    if (n < 64 || std::endian::native != std::endian::little) {
        std::uint64_t w = 0;
        for (int b = 0; b < n; ++b)
            w |= std::uint64_t(row[b] >= threshold) << b;
        return w;
    }
    std::array<std::uint8_t, 64> bytes;
    for (int b = 0; b < 64; ++b) bytes[std::size_t(b)] = row[b] >= threshold;
    std::uint64_t w = 0;
    for (int q = 0; q < 8; ++q) {
        std::uint64_t v;
        std::memcpy(&v, bytes.data() + 8 * q, 8);
        w |= ((v * 0x0102040810204080ull) >> 56) << (8 * q);
    }
    return w;
}

}  // namespace isoray::detail
