// libFuzzer target: the `gen:NAME[:N][:key=value]` spec parser.
//
// Input: the spec text. Every spec is parsed; one that parses is generated
// only when N ≤ kMaxFuzzSamples, since a valid N up to 1024 asks for up to
// 4 GiB of samples and seconds of work, which is the generator doing its
// job, not a finding.

#include <cstddef>
#include <cstdint>
#include <string>

#include "engine/volume/generate_volume.h"
#include "tests/fuzz/fuzz_support.h"

namespace {
constexpr int kMaxFuzzSamples = 24;  // samples per axis
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
    using namespace isoray;
    const std::string spec(reinterpret_cast<const char*>(data), size);
    return fuzz::rejecting_documented_errors([&] {
        const GeneratorSpec s = parse_generator_spec(spec);
        if (s.n > kMaxFuzzSamples) return;
        const GeneratedVolume g = generate_volume(spec);
        (void)value_range(g.volume.view());
        if (s.name != "random") (void)generator_field(spec, {0.1, -0.2, 0.3});
    });
}
