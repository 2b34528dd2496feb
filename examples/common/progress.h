#pragma once
// What the example apps share: progress on a terminal, percentiles of
// timings, and text files written whole or not at all.

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/io/atomic_file.h"

namespace examples {

// The fraction done and the elapsed time on stderr, only on a terminal.
class Progress {
public:
    explicit Progress(std::string program)
        : program_(std::move(program)), enabled_(::isatty(STDERR_FILENO) == 1) {}
    void show(const std::string& what, std::size_t done, std::size_t total) {
        if (!enabled_) return;
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
        std::fprintf(stderr, "\r\033[K[%s %6.2fs] %s %zu/%zu (%.0f%%)", program_.c_str(), s,
                     what.c_str(), done, total,
                     total ? 100.0 * double(done) / double(total) : 100.0);
        std::fflush(stderr);
    }
    ~Progress() {
        if (enabled_) std::fprintf(stderr, "\r\033[K");
    }
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;

private:
    std::string program_;
    bool enabled_;
    std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

struct Percentiles {
    double p50 = 0, p95 = 0, max = 0;
};
// Nearest-rank percentiles of `values` (all zero when empty).
Percentiles percentiles(std::vector<double> values);

// Milliseconds since t0.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
        .count();
}

// `text` as the file at `path`, atomically (isoray::write_file_atomically).
// Inline, so that the isoray CLI uses it without this folder's library.
inline void write_text(const std::filesystem::path& path, const std::string& text) {
    isoray::write_file_atomically(path, [&](const std::filesystem::path& tmp) {
        std::ofstream f(tmp);
        f << text;
        return f.flush().good();
    });
}

}  // namespace examples
