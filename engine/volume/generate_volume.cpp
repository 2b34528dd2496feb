#include "engine/volume/generate_volume.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <map>
#include <numbers>
#include <sstream>
#include <vector>

#include "octree/parallel.h"

namespace isoray {
namespace {


using Spec = GeneratorSpec;

double parse_number(std::string_view text, std::string_view what) {
    double v = 0.0;
    const auto* end = text.data() + text.size();
    const auto r = std::from_chars(text.data(), end, v);
    if (r.ec != std::errc() || r.ptr != end || !std::isfinite(v))
        throw InvalidInput("generator spec: '" + std::string(text) +
                           "' is not a number (" + std::string(what) + ")");
    return v;
}

std::vector<std::string_view> split(std::string_view s, char sep) {
    std::vector<std::string_view> parts;
    std::size_t start = 0;
    for (;;) {
        const std::size_t p = s.find(sep, start);
        parts.push_back(s.substr(start, p - start));
        if (p == std::string_view::npos) break;
        start = p + 1;
    }
    return parts;
}

// Keys each generator accepts, with their defaults.
const std::map<std::string, std::map<std::string, double>>& generator_keys() {
    static const std::map<std::string, std::map<std::string, double>> keys = {
        {"sphere", {{"r", 0.8}}},
        {"torus", {{"R", 0.6}, {"r", 0.25}}},
        {"marschner-lobb", {}},
        {"tangle", {}},
        {"gyroid", {}},
        {"spheres", {{"r", 0.45}, {"gap", 0.5}}},
        {"random", {{"seed", 1.0}, {"border", 0.0}, {"levels", 0.0}}},
    };
    return keys;
}

}  // namespace

GeneratorSpec parse_generator_spec(std::string_view spec) {
    if (!is_generator_spec(spec))
        throw InvalidInput("generator spec must start with 'gen:', got '" +
                           std::string(spec) + "'");
    const auto parts = split(spec.substr(4), ':');
    Spec s;
    s.name = std::string(parts[0]);
    const auto it = generator_keys().find(s.name);
    if (it == generator_keys().end()) {
        std::string names;
        for (const auto& [k, v] : generator_keys()) names += " " + k;
        throw InvalidInput("unknown generator '" + s.name + "' (known:" +
                           names + ")");
    }
    s.keys = it->second;
    for (std::size_t i = 1; i < parts.size(); ++i) {
        const std::string_view p = parts[i];
        const std::size_t eq = p.find('=');
        if (eq == std::string_view::npos) {
            if (i != 1)
                throw InvalidInput("generator spec: sample count must come "
                                   "right after the name in '" +
                                   std::string(spec) + "'");
            const double n = parse_number(p, "samples per axis");
            if (n != std::floor(n) || n < 2 || n > kMaxGeneratedSamples)
                throw InvalidInput(
                    "generator spec: samples per axis must be an integer in "
                    "[2, " + std::to_string(kMaxGeneratedSamples) + "], got " +
                    std::string(p));
            s.n = int(n);
            continue;
        }
        const std::string key(p.substr(0, eq));
        if (!s.keys.contains(key))
            throw InvalidInput("generator '" + s.name + "' has no key '" +
                               key + "'");
        s.keys[key] = parse_number(p.substr(eq + 1), key);
    }
    // Checked here, before generate_volume allocates up to N³ samples.
    if (s.name == "random") {
        const double seed = s.keys.at("seed");
        if (seed < 0 || seed != std::floor(seed) || seed > 9.0e15)
            throw InvalidInput("generator 'random': seed must be a "
                               "non-negative integer");
        const double levels = s.keys.at("levels");
        if (levels < 0 || levels != std::floor(levels) || levels > 1 << 20)
            throw InvalidInput("generator 'random': levels must be an "
                               "integer in [0, 2^20]");
    }
    return s;
}

namespace {

double default_iso(const std::string& name) {
    if (name == "marschner-lobb" || name == "random") return 0.5;
    return 0.0;
}

// SplitMix64 (Steele, Lea & Flood 2014): a counter-based stream, so sample i
// gets the same value whatever order or thread computes it.
std::uint64_t splitmix64(std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ULL;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
}

// Analytic field; h = sample spacing in world units (for `spheres`).
double field(const Spec& s, const Eigen::Vector3d& p, double h) {
    using std::numbers::pi;
    const double x = p.x(), y = p.y(), z = p.z();
    if (s.name == "sphere") return s.keys.at("r") - p.norm();
    if (s.name == "torus") {
        const double q = std::hypot(std::hypot(x, y) - s.keys.at("R"), z);
        return s.keys.at("r") - q;
    }
    if (s.name == "marschner-lobb") {
        // Marschner & Lobb 1994, with f_M = 6 and alpha = 0.25.
        constexpr double fm = 6.0, alpha = 0.25;
        const double rho_r =
            std::cos(2.0 * pi * fm * std::cos(pi * std::hypot(x, y) / 2.0));
        return (1.0 - std::sin(pi * z / 2.0) + alpha * (1.0 + rho_r)) /
               (2.0 * (1.0 + alpha));
    }
    if (s.name == "tangle") {
        const double a = 3 * x, b = 3 * y, c = 3 * z;
        return -(a * a * a * a - 5 * a * a + b * b * b * b - 5 * b * b +
                 c * c * c * c - 5 * c * c + 11.8);
    }
    if (s.name == "gyroid") {
        const double a = 2 * pi * 2 * x, b = 2 * pi * 2 * y, c = 2 * pi * 2 * z;
        return std::sin(a) * std::cos(b) + std::sin(b) * std::cos(c) +
               std::sin(c) * std::cos(a);
    }
    if (s.name == "spheres") {
        const double r = s.keys.at("r");
        const double cx = r + s.keys.at("gap") * h / 2.0;
        const double f1 = r - (p - Eigen::Vector3d(-cx, 0, 0)).norm();
        const double f2 = r - (p - Eigen::Vector3d(cx, 0, 0)).norm();
        return std::max(f1, f2);
    }
    throw InvalidInput("generator '" + s.name + "' has no analytic field");
}

// Samples per z-slice batch handed to one task.
constexpr std::size_t kSliceGrain = 1;

}  // namespace

bool is_generator_spec(std::string_view spec) {
    return spec.substr(0, 4) == "gen:";
}

GeneratedVolume generate_volume(std::string_view spec_text) {
    const Spec s = parse_generator_spec(spec_text);
    VolumeGeometry g;
    g.dims = Eigen::Vector3i::Constant(s.n);
    const double h = 2.0 / double(s.n - 1);
    g.spacing_world = Eigen::Vector3d::Constant(h);
    g.origin_world = Eigen::Vector3d::Constant(-1.0);
    GeneratedVolume out{Volume(g, DType::Float32), default_iso(s.name),
                        s.name};
    const std::span<float> v = out.volume.samples<float>();
    const VolumeView view = out.volume.view();
    const std::size_t n = std::size_t(s.n);

    if (s.name == "random") {
        const double seed = s.keys.at("seed");
        const std::uint64_t base = splitmix64(std::uint64_t(seed));
        const bool border = s.keys.at("border") != 0.0;
        const double levels = s.keys.at("levels");
        const float q = float(levels);
        parallel_for(ExecutionPolicy::Parallel, n, kSliceGrain,
                     [&](std::size_t k0, std::size_t k1) {
            for (std::size_t k = k0; k < k1; ++k)
                for (std::size_t j = 0; j < n; ++j)
                    for (std::size_t i = 0; i < n; ++i) {
                        const std::size_t idx = (k * n + j) * n + i;
                        const bool edge = i == 0 || j == 0 || k == 0 ||
                                          i + 1 == n || j + 1 == n ||
                                          k + 1 == n;
                        const std::uint64_t r = splitmix64(base ^ idx);
                        // Top 24 bits: exactly representable in float32.
                        float u = float(r >> 40) * 0x1p-24f;
                        // Quantised to k/levels: many samples then equal
                        // an isovalue such as 0.5 exactly (tie suites).
                        if (q > 0) u = std::floor(u * q) / q;
                        v[idx] = (border && edge) ? 0.0f : u;
                    }
        });
        return out;
    }

    parallel_for(ExecutionPolicy::Parallel, n, kSliceGrain,
                 [&](std::size_t k0, std::size_t k1) {
        for (std::size_t k = k0; k < k1; ++k)
            for (std::size_t j = 0; j < n; ++j)
                for (std::size_t i = 0; i < n; ++i) {
                    const Eigen::Vector3d p =
                        view.to_world(Eigen::Vector3d(double(i), double(j),
                                                      double(k)));
                    v[(k * n + j) * n + i] = float(field(s, p, h));
                }
    });
    return out;
}

double generator_field(std::string_view spec, const Eigen::Vector3d& p_world) {
    const Spec s = parse_generator_spec(spec);
    return field(s, p_world, 2.0 / double(s.n - 1));
}

}  // namespace isoray
