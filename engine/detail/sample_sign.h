#pragma once
//! \file
//! \brief The sign test "sample ≥ iso" in the sample's own type.
//!
//! The sweeps that find active cells compare every sample; converting each
//! one to double first cost the uniform mesher ~0.5 % of its instructions
//! (callgrind on gen:gyroid:96). `threshold` is the least T whose double is
//! ≥ iso, so v ≥ threshold ⇔ double(v) ≥ iso exactly, for every T; `none`
//! when no T qualifies (an integer type and iso above its range).

#include <cmath>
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

}  // namespace isoray::detail
