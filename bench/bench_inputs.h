#pragma once
// Inputs and measuring helpers shared by the benchmarks: volumes built once
// per run (generation and reading stay out of the timings), page-fault and
// steady-clock counters.

#include <sys/resource.h>

#include <benchmark/benchmark.h>

#include <chrono>
#include <exception>
#include <cstdint>
#include <map>
#include <string>
#include <utility>

#include "engine/volume/generate_volume.h"
#include "engine/detail/stopwatch.h"
#include "engine/io/read_volume.h"

namespace isoray::bench {

// Benchmark argument `shape`: which input.
enum Shape : int { Sphere = 0, Gyroid = 1, Nut = 2, Brainsmall = 3, Torus = 4,
                   MarschnerLobb = 5 };

struct Input {
    Volume volume;
    double isovalue = 0.0;  // field units
    std::string name;
};

// A generator at `res` samples per axis, or a shared data file (res
// ignored) at its header's suggested isovalue.
inline Input load_input(int shape, int res) {
    const auto file = [](const char* name) {
        LoadedVolume v =
            read_volume(std::string(ISORAY_SHARED_DATA_DIR) + "/" + name);
        // Both headers suggest an isovalue (nut: the metal, 127.5;
        // brainsmall: the skin of the head, 30.5).
        return Input{std::move(v.volume), v.suggested_isovalue.value_or(0.0),
                     name};
    };
    if (shape == Nut) return file("nut.nhdr");
    if (shape == Brainsmall) return file("brainsmall.nhdr");
    const char* generator = shape == Sphere   ? "gen:sphere:"
                            : shape == Gyroid ? "gen:gyroid:"
                            : shape == Torus  ? "gen:torus:"
                                              : "gen:marschner-lobb:";
    const std::string spec = generator + std::to_string(res);
    GeneratedVolume g = generate_volume(spec);
    return {std::move(g.volume), g.default_isovalue, spec};
}

// Built once per (shape, res) and kept for the whole run.
inline const Input& input(int shape, int res) {
    static std::map<std::pair<int, int>, Input> cache;
    auto it = cache.find({shape, res});
    if (it == cache.end())
        it = cache.emplace(std::pair{shape, res}, load_input(shape, res)).first;
    return it->second;
}

// input(shape, res), or null after marking the benchmark skipped with the
// reason (a data file missing).
inline const Input* input_or_skip(benchmark::State& state, int shape, int res) {
    try {
        return &input(shape, res);
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return nullptr;
    }
}

inline std::int64_t cell_count(const VolumeView& view) {
    const Eigen::Vector3i& d = view.dims();
    return std::int64_t{d.x() - 1} * (d.y() - 1) * (d.z() - 1);
}

// Minor page faults of this process so far (Linux/POSIX getrusage).
inline long minor_page_faults() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_minflt;
}

using detail::seconds_since;  // steady clock, seconds

}  // namespace isoray::bench
