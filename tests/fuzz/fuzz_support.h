#pragma once
// Shared pieces of the libFuzzer targets: a scratch directory per process
// and the rule that isoray's documented exceptions are a normal rejection.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "engine/exceptions.h"

namespace isoray::fuzz {

//! A directory of this process's own (libFuzzer may run several jobs at
//! once), removed when the process exits normally.
inline const std::filesystem::path& scratch_dir() {
    struct Dir {
        std::filesystem::path path;
        Dir() {
            path = std::filesystem::temp_directory_path() /
                   ("isoray_fuzz_" + std::to_string(::getpid()));
            std::filesystem::create_directories(path);
        }
        ~Dir() {
            std::error_code ec;
            std::filesystem::remove_all(path, ec);
        }
    };
    static const Dir dir;
    return dir.path;
}

inline std::filesystem::path write_scratch(std::string_view name,
                                           std::string_view bytes) {
    const std::filesystem::path p = scratch_dir() / name;
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), std::streamsize(bytes.size()));
    return p;
}

//! Runs `f`; UsageError, IoError and InvalidInput are the readers'
//! documented ways to refuse an input, so they end the run normally.
//! Anything else (another exception, a crash, a sanitizer report, a leak)
//! reaches libFuzzer and fails the run.
template <class F>
int rejecting_documented_errors(F&& f) {
    try {
        f();
    } catch (const UsageError&) {
    } catch (const IoError&) {
    } catch (const InvalidInput&) {
    }
    return 0;
}

}  // namespace isoray::fuzz
