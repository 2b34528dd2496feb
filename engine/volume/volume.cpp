#include "engine/volume/volume.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "engine/detail/huge_pages.h"
#include "octree/parallel.h"

namespace isoray {

std::size_t dtype_size(DType t) {
    return dispatch_dtype(t, [](auto tag) { return sizeof(tag); });
}

std::string_view dtype_name(DType t) {
    switch (t) {
        case DType::UInt8: return "uint8";
        case DType::Int8: return "int8";
        case DType::UInt16: return "uint16";
        case DType::Int16: return "int16";
        case DType::UInt32: return "uint32";
        case DType::Int32: return "int32";
        case DType::Float32: return "float32";
        case DType::Float64: return "float64";
    }
    return "unknown";
}

DType parse_dtype(std::string_view name) {
    for (DType t : {DType::UInt8, DType::Int8, DType::UInt16, DType::Int16,
                    DType::UInt32, DType::Int32, DType::Float32,
                    DType::Float64})
        if (name == dtype_name(t)) return t;
    if (name == "float") return DType::Float32;
    if (name == "double") return DType::Float64;
    throw InvalidInput("unknown dtype '" + std::string(name) +
                       "' (expected uint8, int8, uint16, int16, uint32, "
                       "int32, float32 or float64)");
}

std::uint64_t checked_sample_count(const VolumeGeometry& g) {
    std::uint64_t n = 1;
    for (int a = 0; a < 3; ++a) {
        const long long d = g.dims[a];
        if (d < 1) {
            std::ostringstream s;
            s << "dims must be positive, got " << g.dims.x() << " x "
              << g.dims.y() << " x " << g.dims.z();
            throw InvalidInput(s.str());
        }
        if (n > kMaxSamples / std::uint64_t(d)) {
            std::ostringstream s;
            s << "dims " << g.dims.x() << " x " << g.dims.y() << " x "
              << g.dims.z() << " exceed the limit of " << kMaxSamples
              << " samples";
            throw InvalidInput(s.str());
        }
        n *= std::uint64_t(d);
    }
    for (int a = 0; a < 3; ++a) {
        if (!std::isfinite(g.spacing_world[a]) || g.spacing_world[a] <= 0.0)
            throw InvalidInput("spacing must be finite and positive, got " +
                               std::to_string(g.spacing_world[a]));
        if (!std::isfinite(g.origin_world[a]))
            throw InvalidInput("origin must be finite");
    }
    return n;
}

Volume::Volume(const VolumeGeometry& geometry, DType dtype)
    : geometry_(geometry), dtype_(dtype) {
    const std::uint64_t n = checked_sample_count(geometry);
    // Zero-filled by the resize (value-initialised bytes).
    detail::resize_on_huge_pages(bytes_, std::size_t(n) * dtype_size(dtype));
}

double VolumeView::value(int i, int j, int k) const {
    const std::size_t idx = index(i, j, k);
    return dispatch_dtype(dtype, [&](auto tag) {
        using T = decltype(tag);
        return static_cast<double>(reinterpret_cast<const T*>(data)[idx]);
    });
}

namespace {
// Samples per reduction chunk: large enough to amortise task overhead.
constexpr std::size_t kRangeGrain = std::size_t{1} << 16;
}  // namespace

ValueRange value_range(const VolumeView& v) {
    return dispatch_dtype(v.dtype, [&](auto tag) {
        using T = decltype(tag);
        const T* s = reinterpret_cast<const T*>(v.data);
        const std::size_t n = v.sample_count();
        using MinMax = std::pair<double, double>;
        const MinMax r = parallel_reduce(
            ExecutionPolicy::Parallel, n, kRangeGrain,
            MinMax{std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity()},
            [&](std::size_t b, std::size_t e) {
                T lo = s[b], hi = s[b];
                for (std::size_t i = b; i < e; ++i) {
                    lo = s[i] < lo ? s[i] : lo;
                    hi = s[i] > hi ? s[i] : hi;
                }
                return MinMax{double(lo), double(hi)};
            },
            [](MinMax a, MinMax b) {
                return MinMax{std::min(a.first, b.first),
                              std::max(a.second, b.second)};
            });
        return ValueRange{r.first, r.second};
    });
}

void check_finite(const VolumeView& v) {
    dispatch_dtype(v.dtype, [&](auto tag) {
        using T = decltype(tag);
        if constexpr (std::is_floating_point_v<T>) {
            const T* s = reinterpret_cast<const T*>(v.data);
            const std::size_t n = v.sample_count();
            // First bad index per chunk, the smallest one wins: the message
            // names the same sample for any thread count.
            const std::size_t bad = parallel_reduce(
                ExecutionPolicy::Parallel, n, kRangeGrain, n,
                [&](std::size_t b, std::size_t e) {
                    for (std::size_t i = b; i < e; ++i)
                        if (!std::isfinite(s[i])) return i;
                    return n;
                },
                [](std::size_t a, std::size_t b) { return std::min(a, b); });
            if (bad < n) {
                const std::size_t nx = std::size_t(v.dims().x());
                const std::size_t ny = std::size_t(v.dims().y());
                std::ostringstream m;
                m << "sample (" << bad % nx << ", " << (bad / nx) % ny << ", "
                  << bad / (nx * ny) << ") is "
                  << (std::isnan(s[bad]) ? "NaN" : "infinite")
                  << "; volumes must hold finite values";
                throw InvalidInput(m.str());
            }
        }
    });
}

}  // namespace isoray
