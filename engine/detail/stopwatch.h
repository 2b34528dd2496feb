#pragma once
//! \file
//! \brief Wall time for the stats structs' `seconds` fields (steady clock,
//! seconds): what benchmarks and the CLI report, never what tests check.

#include <chrono>

namespace isoray::detail {

using Clock = std::chrono::steady_clock;

//! Seconds from t0 to now.
inline double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

//! Seconds since the last lap() (or construction), for a sequence of steps.
class Stopwatch {
public:
    double lap() {
        const Clock::time_point now = Clock::now();
        const double s = std::chrono::duration<double>(now - last_).count();
        last_ = now;
        return s;
    }

private:
    Clock::time_point last_ = Clock::now();
};

}  // namespace isoray::detail
