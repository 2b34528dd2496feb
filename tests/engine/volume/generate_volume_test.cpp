#include "engine/volume/generate_volume.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace isoray {
namespace {

using std::numbers::pi;

// Sample (i,j,k) of a generated N³ volume sits at -1 + i·2/(N−1).
Eigen::Vector3d world_of(int n, int i, int j, int k) {
    const double h = 2.0 / (n - 1);
    return {-1 + i * h, -1 + j * h, -1 + k * h};
}

TEST(GenerateVolume, GeometryCoversUnitCubeWithNodeSamples) {
    const GeneratedVolume g = generate_volume("gen:sphere:33");
    const VolumeGeometry& geo = g.volume.geometry();
    EXPECT_EQ(geo.dims, Eigen::Vector3i(33, 33, 33));
    EXPECT_DOUBLE_EQ(geo.spacing_world.x(), 2.0 / 32);
    EXPECT_EQ(geo.origin_world, Eigen::Vector3d(-1, -1, -1));
    EXPECT_EQ(g.volume.dtype(), DType::Float32);
    // Last sample sits exactly at +1.
    EXPECT_DOUBLE_EQ(g.volume.view().to_world(Eigen::Vector3d(32, 32, 32)).x(),
                     1.0);
}

TEST(GenerateVolume, SphereSamplesAreRadiusMinusDistance) {
    const GeneratedVolume g = generate_volume("gen:sphere:17:r=0.5");
    const VolumeView v = g.volume.view();
    // Centre sample (8,8,8) is the origin: value r.
    EXPECT_FLOAT_EQ(float(v.value(8, 8, 8)), 0.5f);
    // Corner sample (0,0,0) at distance √3.
    EXPECT_FLOAT_EQ(float(v.value(0, 0, 0)), float(0.5 - std::sqrt(3.0)));
    // Sample (12,8,8) at x = 0.5: on the surface.
    EXPECT_NEAR(v.value(12, 8, 8), 0.0, 1e-7);
    EXPECT_EQ(g.default_isovalue, 0.0);
}

TEST(GenerateVolume, TorusIsZeroOnTubeCircle) {
    // Point (R + r, 0, 0) lies on the torus; (R, 0, 0) is the tube centre.
    const std::string spec = "gen:torus:64:R=0.5:r=0.2";
    EXPECT_NEAR(generator_field(spec, {0.7, 0, 0}), 0.0, 1e-15);
    EXPECT_NEAR(generator_field(spec, {0, 0.5, 0}), 0.2, 1e-15);
    EXPECT_NEAR(generator_field(spec, {0, 0, 0}), 0.2 - 0.5, 1e-15);
}

TEST(GenerateVolume, MarschnerLobbMatchesClosedForm) {
    // At the origin: rho_r(0) = cos(2π·6·cos 0) = 1, so
    // rho = (1 − 0 + 0.25·2) / 2.5 = 0.6.
    EXPECT_NEAR(generator_field("gen:marschner-lobb:41", {0, 0, 0}), 0.6,
                1e-15);
    // At z = 1: sin(π/2) = 1; at r = 1: cos(π/2) = 0, rho_r = 1 ⇒ 0.5/2.5.
    EXPECT_NEAR(generator_field("gen:marschner-lobb:41", {1, 0, 1}), 0.2,
                1e-15);
    EXPECT_EQ(generate_volume("gen:marschner-lobb:9").default_isovalue, 0.5);
}

TEST(GenerateVolume, TangleAndGyroidMatchClosedForm) {
    // Tangle at the origin: −11.8 (outside); at p = (0.5,0,0), x = 1.5:
    // −(5.0625 − 11.25 + 11.8).
    EXPECT_NEAR(generator_field("gen:tangle", {0, 0, 0}), -11.8, 1e-12);
    EXPECT_NEAR(generator_field("gen:tangle", {0.5, 0, 0}),
                -(5.0625 - 11.25 + 11.8), 1e-12);
    // Gyroid at p = (1/8, 0, 0): sin(π/2)·cos 0 + 0 + 0·cos(π/2) = 1.
    EXPECT_NEAR(generator_field("gen:gyroid", {0.125, 0, 0}), 1.0, 1e-12);
    EXPECT_NEAR(generator_field("gen:gyroid", {0, 0, 0}), 0.0, 1e-15);
}

TEST(GenerateVolume, SpheresAreGapVoxelsApart) {
    // N = 41 ⇒ h = 0.05; gap = 2 voxels ⇒ the inner surface points are at
    // x = ±h and the origin is h outside both spheres.
    const std::string spec = "gen:spheres:41:r=0.4:gap=2";
    EXPECT_NEAR(generator_field(spec, {0.05, 0, 0}), 0.0, 1e-15);
    EXPECT_NEAR(generator_field(spec, {-0.05, 0, 0}), 0.0, 1e-15);
    EXPECT_NEAR(generator_field(spec, {0, 0, 0}), -0.05, 1e-15);
    EXPECT_NEAR(generator_field(spec, {0.45, 0, 0}), 0.4, 1e-15);
}

TEST(GenerateVolume, RandomIsSeededUniformAndBordered) {
    const GeneratedVolume a = generate_volume("gen:random:12:seed=7");
    const GeneratedVolume b = generate_volume("gen:random:12:seed=7");
    const GeneratedVolume c = generate_volume("gen:random:12:seed=8");
    EXPECT_TRUE(std::ranges::equal(a.volume.bytes(), b.volume.bytes()));
    EXPECT_FALSE(std::ranges::equal(a.volume.bytes(), c.volume.bytes()));
    const auto s = a.volume.view().samples<float>();
    double mean = 0;
    for (float x : s) {
        EXPECT_GE(x, 0.0f);
        EXPECT_LT(x, 1.0f);
        mean += x;
    }
    mean /= double(s.size());
    // 1728 i.i.d. U[0,1): standard error 0.289/√1728 ≈ 0.007.
    EXPECT_NEAR(mean, 0.5, 0.035);
    EXPECT_EQ(a.default_isovalue, 0.5);

    const GeneratedVolume d = generate_volume("gen:random:12:seed=7:border=1");
    const VolumeView v = d.volume.view();
    for (int k = 0; k < 12; ++k)
        for (int j = 0; j < 12; ++j)
            for (int i = 0; i < 12; ++i) {
                const bool edge = i == 0 || j == 0 || k == 0 || i == 11 ||
                                  j == 11 || k == 11;
                if (edge) EXPECT_EQ(v.value(i, j, k), 0.0);
                else EXPECT_EQ(v.value(i, j, k), a.volume.view().value(i, j, k));
            }
}

TEST(GenerateVolume, RandomLevelsQuantiseToMultiplesOfOneOverL) {
    const GeneratedVolume g = generate_volume("gen:random:10:seed=3:levels=4");
    int at_half = 0;
    for (float x : g.volume.view().samples<float>()) {
        EXPECT_EQ(x * 4, std::floor(x * 4));
        at_half += x == 0.5f;
    }
    // 1000 samples, each 0.5 with probability 1/4.
    EXPECT_GT(at_half, 150);
    EXPECT_LT(at_half, 350);
}

TEST(GenerateVolume, SampledValuesEqualAnalyticFieldInFloat) {
    const int n = 9;
    for (const char* spec : {"gen:sphere:9", "gen:torus:9", "gen:gyroid:9",
                             "gen:tangle:9", "gen:marschner-lobb:9",
                             "gen:spheres:9"}) {
        SCOPED_TRACE(spec);
        const GeneratedVolume g = generate_volume(spec);
        const VolumeView v = g.volume.view();
        for (int k = 0; k < n; k += 3)
            for (int j = 0; j < n; j += 2)
                for (int i = 0; i < n; ++i)
                    EXPECT_EQ(float(v.value(i, j, k)),
                              float(generator_field(spec, world_of(n, i, j, k))));
    }
}

TEST(GenerateVolume, BadSpecsAreRejectedWithReason) {
    auto message = [](const char* spec) {
        try {
            generate_volume(spec);
        } catch (const InvalidInput& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    EXPECT_NE(message("gen:cube:32").find("unknown generator"),
              std::string::npos);
    EXPECT_NE(message("gen:sphere:1").find("samples per axis"),
              std::string::npos);
    EXPECT_NE(message("gen:sphere:5000").find("samples per axis"),
              std::string::npos);
    EXPECT_NE(message("gen:sphere:12.5").find("samples per axis"),
              std::string::npos);
    EXPECT_NE(message("gen:sphere:32:q=1").find("no key 'q'"),
              std::string::npos);
    EXPECT_NE(message("gen:sphere:32:r=abc").find("not a number"),
              std::string::npos);
    EXPECT_NE(message("gen:random:8:seed=-1").find("seed"), std::string::npos);
    EXPECT_THROW(generator_field("gen:random:8", {0, 0, 0}), InvalidInput);
}


TEST(ParseGeneratorSpec, GivesNameSamplesAndKeysWithDefaults) {
    const GeneratorSpec s = parse_generator_spec("gen:torus:40:r=0.125");
    EXPECT_EQ(s.name, "torus");
    EXPECT_EQ(s.n, 40);
    EXPECT_EQ(s.keys.at("r"), 0.125);
    EXPECT_EQ(s.keys.at("R"), 0.6);
    EXPECT_EQ(parse_generator_spec("gen:sphere").n, kDefaultGeneratedSamples);
}

TEST(ParseGeneratorSpec, HugeOrNonIntegerSampleCountsAreRejectedBeforeAnyAllocation) {
    // Each of these would ask for terabytes of float32 samples if the count
    // reached the allocation.
    for (const char* spec : {"gen:sphere:100000", "gen:sphere:1e300",
                             "gen:sphere:inf", "gen:sphere:nan",
                             "gen:sphere:-64", "gen:sphere:0x40"}) {
        SCOPED_TRACE(spec);
        try {
            generate_volume(spec);
            ADD_FAILURE() << "accepted";
        } catch (const InvalidInput& e) {
            EXPECT_NE(std::string(e.what()).find("samples per axis"),
                      std::string::npos)
                << e.what();
        }
    }
}

// The random generator's keys used to be checked after the N³ volume was
// allocated (4 GiB at N = 1024); now the parser refuses them first.
TEST(ParseGeneratorSpec, BadRandomKeysAreRejectedByTheParser) {
    for (const char* spec :
         {"gen:random:1024:seed=-1", "gen:random:1024:seed=0.5",
          "gen:random:1024:levels=-2", "gen:random:1024:levels=2000000"}) {
        SCOPED_TRACE(spec);
        EXPECT_THROW(parse_generator_spec(spec), InvalidInput);
    }
}

}  // namespace
}  // namespace isoray
