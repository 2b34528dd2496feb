#pragma once
// The peers' common input: a volume's samples as float, x fastest, the
// layout OpenVDB's Dense grid reads.

#include <algorithm>
#include <vector>

#include "engine/volume/volume.h"

namespace isoray::peers {

inline std::vector<float> samples_as_float(const VolumeView& view) {
    std::vector<float> out(view.sample_count());
    dispatch_dtype(view.dtype, [&](auto tag) {
        using T = decltype(tag);
        const auto s = view.samples<T>();
        std::transform(s.begin(), s.end(), out.begin(), [](T v) { return static_cast<float>(v); });
    });
    return out;
}

}  // namespace isoray::peers
