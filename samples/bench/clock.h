// dao-bench's host timing helpers, shared by its comparisons.
#pragma once

#include <algorithm>
#include <chrono>
#include <vector>

namespace dao::bench {

using Clock = std::chrono::steady_clock;

inline double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

/// The median of v (the mean of the middle two for an even count; 0 when empty).
inline double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace dao::bench
