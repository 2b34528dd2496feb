// libFuzzer target: the header-less raw reader through read_volume.
//
// Input: bytes 0–2 give the dims (1 + b % 16 each), byte 3 the dtype
// (b % 8) and, in bit 3, the byte order; the rest is the file. Most inputs
// then have the wrong size (a documented rejection); the fuzzer learns the
// sizes that match.

#include <cstddef>
#include <cstdint>
#include <string_view>

#include "engine/io/read_volume.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data,
                                      std::size_t size) {
    if (size < 4) return 0;
    using namespace isoray;
    ReadParams params;
    params.dims = Eigen::Vector3i(1 + data[0] % 16, 1 + data[1] % 16,
                                  1 + data[2] % 16);
    params.dtype = DType(data[3] % 8);
    params.big_endian = (data[3] & 8) != 0;
    const std::string path =
        fuzz::write_scratch("fuzz.raw",
                            {reinterpret_cast<const char*>(data) + 4, size - 4})
            .string();
    return fuzz::rejecting_documented_errors([&] {
        const LoadedVolume v = read_volume(path, params);
        (void)value_range(v.volume.view());
    });
}
