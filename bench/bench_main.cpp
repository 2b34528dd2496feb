// isoray benchmark driver: prints what the numbers were measured on, then
// runs every registered benchmark (Google Benchmark flags apply).

#include <benchmark/benchmark.h>

#include <fstream>
#include <iostream>
#include <string>
#include <thread>

namespace {

// "model name" of the first processor in /proc/cpuinfo (Linux), else
// "unknown".
std::string cpu_model() {
    std::ifstream in("/proc/cpuinfo");
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("model name", 0) != 0) continue;
        const std::size_t colon = line.find(':');
        if (colon == std::string::npos) break;
        const std::size_t start = line.find_first_not_of(' ', colon + 1);
        return start == std::string::npos ? "unknown" : line.substr(start);
    }
    return "unknown";
}

// Derived from the compiler's own macros: the bench target gets no
// build-type define, and these say what matters for timing.
std::string build_type() {
    std::string s;
#ifdef __OPTIMIZE__
    s = "optimised";
#else
    s = "unoptimised";
#endif
#ifdef NDEBUG
    s += ", NDEBUG";
#else
    s += ", assertions on";
#endif
#if defined(__SANITIZE_ADDRESS__)
    s += ", AddressSanitizer";
#endif
#ifdef ISORAY_WITH_TBB
    s += ", TBB";
#else
    s += ", serial (no TBB)";
#endif
    return s;
}

std::string compiler() {
#if defined(__clang__)
    return "clang " __clang_version__;
#elif defined(__GNUC__)
    return "g++ " __VERSION__;
#else
    return "unknown";
#endif
}

}  // namespace

int main(int argc, char** argv) {
    const std::string threads =
        std::to_string(std::thread::hardware_concurrency());
    std::cout << "isoray benchmarks\n"
              << "  cpu:              " << cpu_model() << "\n"
              << "  hardware threads: " << threads << "\n"
              << "  build:            " << build_type() << "\n"
              << "  compiler:         " << compiler() << "\n"
              << std::endl;
    benchmark::AddCustomContext("isoray_cpu", cpu_model());
    benchmark::AddCustomContext("isoray_hardware_threads", threads);
    benchmark::AddCustomContext("isoray_build", build_type());
    benchmark::AddCustomContext("isoray_compiler", compiler());

    benchmark::Initialize(&argc, argv);
    if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
