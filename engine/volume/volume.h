#pragma once
//! \file
//! \brief Scalar volumes: an owning `Volume` and a non-owning `VolumeView`.
//!
//! Samples are grid nodes (vertex-centred): sample (i, j, k) sits at
//! `origin_world + (i·sx, j·sy, k·sz)` in world units, x varies fastest in
//! memory, and values are kept in their native type (never widened: a 100 MB
//! uint8 CT stays 100 MB). Kernels are written once as templates and reached
//! through `dispatch_dtype`.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/exceptions.h"

namespace isoray {

enum class DType : std::uint8_t {
    UInt8,
    Int8,
    UInt16,
    Int16,
    UInt32,
    Int32,
    Float32,
    Float64
};

//! Bytes per sample.
std::size_t dtype_size(DType t);
//! Lower-case name: "uint8", "int16", "float32", ...
std::string_view dtype_name(DType t);
//! Parses a dtype name ("uint8" ... "float64"; also "float" and "double").
//! \throw InvalidInput for an unknown name.
DType parse_dtype(std::string_view name);

//! Calls `f(T{})` with the C++ sample type of `t` and returns its result.
template <class F>
decltype(auto) dispatch_dtype(DType t, F&& f) {
    switch (t) {
        case DType::UInt8: return f(std::uint8_t{});
        case DType::Int8: return f(std::int8_t{});
        case DType::UInt16: return f(std::uint16_t{});
        case DType::Int16: return f(std::int16_t{});
        case DType::UInt32: return f(std::uint32_t{});
        case DType::Int32: return f(std::int32_t{});
        case DType::Float32: return f(float{});
        case DType::Float64: return f(double{});
    }
    return f(std::uint8_t{});
}

template <class T>
constexpr DType dtype_of();
template <> constexpr DType dtype_of<std::uint8_t>() { return DType::UInt8; }
template <> constexpr DType dtype_of<std::int8_t>() { return DType::Int8; }
template <> constexpr DType dtype_of<std::uint16_t>() { return DType::UInt16; }
template <> constexpr DType dtype_of<std::int16_t>() { return DType::Int16; }
template <> constexpr DType dtype_of<std::uint32_t>() { return DType::UInt32; }
template <> constexpr DType dtype_of<std::int32_t>() { return DType::Int32; }
template <> constexpr DType dtype_of<float>() { return DType::Float32; }
template <> constexpr DType dtype_of<double>() { return DType::Float64; }

//! Where the samples sit in world space.
struct VolumeGeometry {
    Eigen::Vector3i dims = Eigen::Vector3i::Zero();  //!< samples per axis
    Eigen::Vector3d spacing_world = Eigen::Vector3d::Ones();  //!< world units
    Eigen::Vector3d origin_world = Eigen::Vector3d::Zero();   //!< sample 0
};

//! Largest accepted sample count (2^36 samples, 64 GiB of uint8): anything
//! larger is treated as a corrupt header rather than attempted.
inline constexpr std::uint64_t kMaxSamples = std::uint64_t{1} << 36;

//! Validates dims (each ≥ 1, product ≤ kMaxSamples, no overflow) and spacing
//! (finite, > 0) and returns the sample count.
//! \throw InvalidInput naming the offending value.
std::uint64_t checked_sample_count(const VolumeGeometry& g);

//! Non-owning view of a volume; cheap to copy.
struct VolumeView {
    VolumeGeometry geometry;
    DType dtype = DType::Float32;
    const std::byte* data = nullptr;  //!< native-endian samples, x fastest

    const Eigen::Vector3i& dims() const { return geometry.dims; }
    std::size_t sample_count() const {
        return std::size_t(geometry.dims.x()) * std::size_t(geometry.dims.y()) *
               std::size_t(geometry.dims.z());
    }
    std::size_t index(int i, int j, int k) const {
        return (std::size_t(k) * std::size_t(geometry.dims.y()) +
                std::size_t(j)) * std::size_t(geometry.dims.x()) +
               std::size_t(i);
    }
    //! Typed access; `T` must match `dtype` (checked, throws InvalidInput).
    template <class T>
    std::span<const T> samples() const {
        if (dtype_of<T>() != dtype)
            throw InvalidInput("volume: sample type mismatch");
        return {reinterpret_cast<const T*>(data), sample_count()};
    }
    //! Sample (i, j, k) as double; a slow generic accessor for tests and I/O.
    double value(int i, int j, int k) const;
    //! World position of sample (i, j, k).
    Eigen::Vector3d to_world(const Eigen::Vector3d& ijk_index) const {
        return geometry.origin_world +
               geometry.spacing_world.cwiseProduct(ijk_index);
    }
};

//! Owning volume.
class Volume {
public:
    Volume() = default;
    //! Zero-filled volume. \throw InvalidInput on bad geometry.
    Volume(const VolumeGeometry& geometry, DType dtype);

    VolumeView view() const { return {geometry_, dtype_, bytes_.data()}; }
    const VolumeGeometry& geometry() const { return geometry_; }
    VolumeGeometry& geometry() { return geometry_; }
    DType dtype() const { return dtype_; }
    std::span<std::byte> bytes() { return bytes_; }
    std::span<const std::byte> bytes() const { return bytes_; }
    template <class T>
    std::span<T> samples() {
        if (dtype_of<T>() != dtype_)
            throw InvalidInput("volume: sample type mismatch");
        return {reinterpret_cast<T*>(bytes_.data()), bytes_.size() / sizeof(T)};
    }

private:
    VolumeGeometry geometry_;
    DType dtype_ = DType::Float32;
    std::vector<std::byte> bytes_;
};

struct ValueRange {
    double min = 0.0;
    double max = 0.0;
};

//! Smallest and largest sample.
ValueRange value_range(const VolumeView& v);

//! \throw InvalidInput naming the first (i, j, k) holding NaN or ±Inf.
//! Integer volumes always pass.
void check_finite(const VolumeView& v);

}  // namespace isoray
