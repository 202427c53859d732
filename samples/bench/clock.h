// dao-bench's host timing helpers and the equal-error interpolation, shared by its comparisons.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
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

/// A competitor measured at rising effort (rays, depth maps): its cost and MAE at each step. The
/// cost at which it first reaches `target` MAE, interpolated log-log between the two steps around
/// it; none when no step reaches it. atFirst: the first step already does (the cost is an upper
/// bound).
struct EqualError {
    std::optional<double> cost;
    bool atFirst = false;
    double step = 0.0;  ///< the effort there, interpolated the same way (log-log)
};
inline EqualError equalError(const std::vector<double>& effort, const std::vector<double>& cost,
                             const std::vector<double>& mae, double target) {
    EqualError e;
    for (size_t i = 0; i < mae.size(); ++i) {
        if (mae[i] > target) continue;
        e.cost = cost[i];
        e.step = effort[i];
        e.atFirst = i == 0;
        if (i > 0 && mae[i] < mae[i - 1] && mae[i] > 0.0 && target > 0.0) {
            const double t = (std::log(target) - std::log(mae[i - 1])) / (std::log(mae[i]) - std::log(mae[i - 1]));
            e.cost = std::exp(std::log(cost[i - 1]) + t * (std::log(cost[i]) - std::log(cost[i - 1])));
            e.step = std::exp(std::log(effort[i - 1]) + t * (std::log(effort[i]) - std::log(effort[i - 1])));
        }
        break;
    }
    return e;
}

}  // namespace dao::bench
