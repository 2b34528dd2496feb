#include "engine/volume/volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace isoray {
namespace {

TEST(Volume, DtypeNamesRoundTripAndSizesAreNative) {
    for (DType t : {DType::UInt8, DType::Int8, DType::UInt16, DType::Int16,
                    DType::UInt32, DType::Int32, DType::Float32,
                    DType::Float64}) {
        EXPECT_EQ(parse_dtype(dtype_name(t)), t);
        dispatch_dtype(t, [&](auto tag) {
            EXPECT_EQ(dtype_size(t), sizeof(tag));
            EXPECT_EQ(dtype_of<decltype(tag)>(), t);
        });
    }
    EXPECT_EQ(parse_dtype("float"), DType::Float32);
    EXPECT_THROW(parse_dtype("complex64"), InvalidInput);
}

TEST(Volume, KeepsNativeTypeWithoutWidening) {
    const VolumeGeometry g{.dims = {16, 8, 4}};
    const Volume v(g, DType::UInt8);
    EXPECT_EQ(v.bytes().size(), 16u * 8u * 4u);  // one byte per sample
    EXPECT_THROW(v.view().samples<float>(), InvalidInput);
}

TEST(Volume, BadGeometryIsRejected) {
    EXPECT_THROW(Volume(VolumeGeometry{.dims = {0, 4, 4}}, DType::UInt8),
                 InvalidInput);
    EXPECT_THROW(Volume(VolumeGeometry{.dims = {4, -2, 4}}, DType::UInt8),
                 InvalidInput);
    // 2^31-1 cubed overflows 64 bits in bytes and exceeds kMaxSamples.
    const int big = std::numeric_limits<int>::max();
    EXPECT_THROW(checked_sample_count(VolumeGeometry{.dims = {big, big, big}}),
                 InvalidInput);
    VolumeGeometry s{.dims = {2, 2, 2}};
    s.spacing_world = {1, 0, 1};
    EXPECT_THROW(checked_sample_count(s), InvalidInput);
    s.spacing_world = {1, std::nan(""), 1};
    EXPECT_THROW(checked_sample_count(s), InvalidInput);
}

TEST(Volume, IndexIsXFastestAndWorldIsOriginPlusSpacing) {
    VolumeGeometry g{.dims = {3, 4, 5}};
    g.spacing_world = {0.5, 2, 3};
    g.origin_world = {1, -1, 0};
    Volume v(g, DType::Int16);
    auto s = v.samples<std::int16_t>();
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = std::int16_t(i);
    const VolumeView view = v.view();
    EXPECT_EQ(view.index(2, 1, 0), 5u);
    EXPECT_EQ(view.value(1, 2, 3), double(1 + 3 * (2 + 4 * 3)));
    EXPECT_EQ(view.to_world({2, 1, 1}), Eigen::Vector3d(2, 1, 3));
}

TEST(Volume, ValueRangeFindsExtremesInEveryType) {
    Volume v(VolumeGeometry{.dims = {70, 50, 30}}, DType::Float64);
    auto s = v.samples<double>();
    for (std::size_t i = 0; i < s.size(); ++i) s[i] = std::sin(double(i));
    s[77777] = -3.5;
    s[s.size() - 1] = 9.25;
    const ValueRange r = value_range(v.view());
    EXPECT_EQ(r.min, -3.5);
    EXPECT_EQ(r.max, 9.25);

    Volume u(VolumeGeometry{.dims = {4, 4, 4}}, DType::UInt16);
    u.samples<std::uint16_t>()[10] = 60000;
    EXPECT_EQ(value_range(u.view()).max, 60000.0);
    EXPECT_EQ(value_range(u.view()).min, 0.0);
}

TEST(Volume, CheckFiniteNamesTheFirstBadSample) {
    Volume v(VolumeGeometry{.dims = {4, 5, 6}}, DType::Float32);
    EXPECT_NO_THROW(check_finite(v.view()));
    v.samples<float>()[v.view().index(3, 2, 5)] =
        std::numeric_limits<float>::infinity();
    v.samples<float>()[v.view().index(1, 4, 5)] = std::nanf("");
    try {
        check_finite(v.view());
        FAIL() << "no error";
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("(3, 2, 5) is infinite"),
                  std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace isoray
