// libFuzzer target: NRRD header and data through read_volume (Teem).
//
// Input: byte 0 picks the layout. Even: the rest is one attached
// "fuzz.nrrd". Odd: the rest up to the first empty line ("\n\n") is a
// detached header "fuzz.nhdr" and what follows it is "fuzz.raw" next to it
// (seed headers say "data file: fuzz.raw"; "fuzz.raw.gz" is written too).

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/io/read_volume.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
    if (size == 0) return 0;
    using namespace isoray;
    const std::string_view bytes(reinterpret_cast<const char*>(data) + 1,
                                 size - 1);
    std::string spec;
    if (data[0] % 2 == 0) {
        spec = fuzz::write_scratch("fuzz.nrrd", bytes).string();
    } else {
        const std::size_t cut = bytes.find("\n\n");
        const std::string_view header = bytes.substr(0, cut);
        const std::string_view body = cut == std::string_view::npos
                                          ? std::string_view{}
                                          : bytes.substr(cut + 2);
        spec = fuzz::write_scratch("fuzz.nhdr", header).string();
        fuzz::write_scratch("fuzz.raw", body);
        fuzz::write_scratch("fuzz.raw.gz", body);
    }
    return fuzz::rejecting_documented_errors([&] {
        const LoadedVolume v = read_volume(spec);
        // What a caller does next: look at every sample.
        (void)value_range(v.volume.view());
    });
}
