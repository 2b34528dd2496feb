#pragma once
//! \file
//! \brief Samples of a volume by grid index, optionally padded by one layer
//! at the volume's minimum (the close_boundary convention: every surface
//! closes), for the meshers' passes that read cells and edges.

#include <array>
#include <cstddef>

#include "engine/cell/cube.h"
#include "engine/volume/volume.h"

namespace isoray::detail {

// Samples by grid index, in volume coordinates; with `padded`, indices one
// step outside the volume read `outside` (the close_boundary padding).
// Not templated on the sample type: one dtype switch per call (per cell in
// corners()), which the branch predictor resolves; the one pass that reads
// every sample (sign bits) is templated instead.
struct PaddedSampler {
    VolumeView view;
    long nx = 0, ny = 0, nz = 0;
    bool padded = false;
    double outside = 0.0;
    bool inside(long i, long j, long k) const {
        return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz;
    }
    std::size_t index(long i, long j, long k) const {
        return (std::size_t(k) * std::size_t(ny) + std::size_t(j)) *
                   std::size_t(nx) +
               std::size_t(i);
    }
    double operator()(long i, long j, long k) const {
        if (padded && !inside(i, j, k)) return outside;
        return dispatch_dtype(view.dtype, [&](auto tag) {
            using T = decltype(tag);
            return double(reinterpret_cast<const T*>(view.data)[index(i, j, k)]);
        });
    }
    // The 8 corners of cell (i, j, k) (cube::kCornerOffset order).
    void corners(long i, long j, long k, std::array<double, 8>& out) const {
        dispatch_dtype(view.dtype, [&](auto tag) {
            using T = decltype(tag);
            const T* s = reinterpret_cast<const T*>(view.data);
            for (int q = 0; q < 8; ++q) {
                const auto& o = cube::kCornerOffset[std::size_t(q)];
                const long x = i + o[0], y = j + o[1], z = k + o[2];
                out[std::size_t(q)] = padded && !inside(x, y, z)
                                          ? outside
                                          : double(s[index(x, y, z)]);
            }
        });
    }
};

}  // namespace isoray::detail
