// dao-bench --versus-rays and --popping: see versus.h.
#include "versus.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <optional>

#include "clock.h"
#include "dao/reference.h"
#include "dao/prepared_scene.h"
#include "tool.h"

namespace dao::bench {

namespace {

FrameInputs frameAt(const PreparedScene& s, float time, const OcclusionSettings& settings) {
    FrameInputs in = s.frameAt(time);
    in.occlusion = settings;
    in.mode = DAO_MODE_AO;
    return in;
}

std::vector<float> accessibilityOf(Renderer& renderer) {
    std::vector<float> a;
    for (const shader::Occlusion& o : renderer.occlusion()) a.push_back(o.bentAccessibility.w);
    return a;
}

// The value at fraction q of the sorted values (nearest rank).
double quantile(std::vector<float>& v, double q) {
    if (v.empty()) return 0.0;
    const size_t rank = size_t(std::ceil(q * double(v.size())));
    const size_t k = std::min(v.size() - 1, rank > 0 ? rank - 1 : 0);
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(k), v.end());
    return v[k];
}

// The per-frame AO work (disks, refit and the occlusion passes) of `frames` renders of `in` after
// `warmup`, in ms.
std::vector<double> timeAoWork(Renderer& renderer, const FrameInputs& in, Timing timing, int frames, int warmup) {
    std::vector<double> aoMs;
    for (int f = 0; f < warmup + frames; ++f) {
        renderer.render(in, timing);
        renderer.checkWalksComplete();
        if (f < warmup) continue;
        double ms = 0.0;
        for (const auto& p : renderer.passTimes())
            if (p.name == "disks" || p.name == "refit" || p.name == "occlusion1" || p.name == "occlusion2")
                ms += p.milliseconds;
        aoMs.push_back(ms);
    }
    return aoMs;
}

// The fastest of each ray count's calls (at least 3, or 300 ms in all: the machine is shared and
// noisy), with the last call's accessibility in `traced`.
double timeRays(const DaoFrame& d, const PreparedScene& s, uint32_t rays, std::vector<float>& traced) {
    ReferenceOptions ro;
    ro.rays = rays;
    ro.seed = 2;  // independent of the reference's rays
    std::vector<double> runs;
    for (double spent = 0.0; runs.size() < 3 || (spent < 300.0 && runs.size() < 20);) {
        const Clock::time_point t0 = Clock::now();
        traced = rayTracedAccessibility(d.positions, d.normals, s.refinement.triangles, ro);
        runs.push_back(msSince(t0));
        spent += runs.back();
    }
    return *std::min_element(runs.begin(), runs.end());
}

}  // namespace

DaoFrame measureDao(gpu::Context& context, const PreparedScene& s, const OcclusionSettings& settings, Timing timing,
                    float time, int frames, int warmup) {
    Renderer renderer(context, s, 64, 64);
    const FrameInputs in = frameAt(s, time, settings);
    const std::vector<double> aoMs = timeAoWork(renderer, in, timing, frames, warmup);
    DaoFrame d;
    d.ms = median(aoMs);
    d.fastestMs = aoMs.empty() ? 0.0 : *std::min_element(aoMs.begin(), aoMs.end());
    for (const glm::vec4& p : renderer.refinedPositions()) d.positions.emplace_back(p);
    for (const shader::Disk& disk : renderer.disks()) d.normals.emplace_back(disk.normal);
    const std::vector<float> dao = accessibilityOf(renderer);

    ReferenceOptions reference;
    reference.rays = 1024;
    reference.seed = 1;
    reference.progress = [](float f) { tool::progress("reference " + std::to_string(int(100.0f * f)) + "%"); };
    d.truth = rayTracedAccessibility(d.positions, d.normals, s.refinement.triangles, reference);
    tool::endProgress();
    d.mae = compareAccessibility(dao, d.truth).mae;
    std::printf("dao: %.2f ms of AO work per frame (disks + refit + occlusion; the fastest of %zu frames, median %.2f), "
                "MAE %.4f against 1024 rays\n",
                d.fastestMs, aoMs.size(), d.ms, d.mae);
    return d;
}

nlohmann::json versusRays(gpu::Context& context, const PreparedScene& s, const OcclusionSettings& settings, Timing timing,
                          float time, int frames, int warmup, int rounds) {
    const DaoFrame d = measureDao(context, s, settings, timing, time, frames, warmup);
    const double daoMae = d.mae;
    std::printf("%8s %12s %8s\n", "rays", "embree ms", "MAE");

    nlohmann::json rows = nlohmann::json::array();
    std::vector<double> rayCounts, ms, mae;
    for (uint32_t rays = 4; rays <= 1024; rays *= 2) {
        std::vector<float> traced;
        ms.push_back(timeRays(d, s, rays, traced));
        rayCounts.push_back(double(rays));
        mae.push_back(compareAccessibility(traced, d.truth).mae);
        rows.push_back({{"rays", rays}, {"ms", ms.back()}, {"mae", mae.back()}});
        std::printf("%8u %12.2f %8.4f\n", rays, ms.back(), mae.back());
    }
    const EqualError at = equalError(rayCounts, ms, mae, daoMae);
    const bool atFewest = at.atFirst;  // Embree's cheapest setting already reaches dao's MAE: its time is an upper bound

    // Round 1 is the sweep above, against dao's frames before it. Each further round times dao's
    // frames again (a new renderer, with its warm-up) and then Embree at the ray counts around
    // dao's MAE only: the MAEs do not change (the same seed), the times do, and a round's two
    // times lie seconds apart.
    struct Round {
        double daoMs = 0.0, daoMedianMs = 0.0;  // the fastest and the median of its frames
        std::optional<double> equalMs;
    };
    std::vector<Round> done = {{d.fastestMs, d.ms, at.cost}};
    size_t upper = 0;  // the ray count at or below dao's MAE
    while (upper < mae.size() && mae[upper] > daoMae) upper++;
    for (int r = 1; r < rounds && at.cost; ++r) {
        Renderer renderer(context, s, 64, 64);
        const std::vector<double> aoMs = timeAoWork(renderer, frameAt(s, time, settings), timing, frames, warmup);
        std::vector<double> roundMs = ms;
        std::vector<float> traced;
        for (size_t i = upper > 0 ? upper - 1 : 0; i <= upper; ++i)
            roundMs[i] = timeRays(d, s, uint32_t(rayCounts[i]), traced);
        done.push_back({*std::min_element(aoMs.begin(), aoMs.end()), median(aoMs),
                        equalError(rayCounts, roundMs, mae, daoMae).cost});
        std::printf("round %d/%d: dao %.2f ms, Embree at dao's MAE %.2f ms, ratio %.2f\n", r + 1, rounds, done.back().daoMs,
                    *done.back().equalMs, *done.back().equalMs / std::max(done.back().daoMs, 1e-6));
    }
    const auto ratioOf = [](const Round& r) { return *r.equalMs / std::max(r.daoMs, 1e-6); };
    nlohmann::json roundRows = nlohmann::json::array(), equal = nullptr, ratio = nullptr;
    double daoMs = d.fastestMs, daoMedianMs = d.ms;
    if (at.cost) {
        for (const Round& r : done) roundRows.push_back({{"dao_ms", r.daoMs}, {"equal_error_ms", *r.equalMs}, {"ratio", ratioOf(r)}});
        // The round of the median ratio (the lower middle one of an even count), whole: its ratio is
        // its own Embree time over its own dao time.
        std::vector<Round> sorted = done;
        std::sort(sorted.begin(), sorted.end(), [&](const Round& a, const Round& b) { return ratioOf(a) < ratioOf(b); });
        const Round& middle = sorted[(sorted.size() - 1) / 2];
        daoMs = middle.daoMs;
        daoMedianMs = middle.daoMedianMs;
        equal = *middle.equalMs;
        ratio = ratioOf(middle);
    }
    if (equal.is_null())
        std::printf("Embree does not reach dao's MAE with 1024 rays\n");
    else
        std::printf("Embree at dao's MAE: %.2f ms; dao is %.2fx %s%s\n", equal.get<double>(), ratio.get<double>(),
                    ratio.get<double>() >= 1.0 ? "faster" : "slower (the ratio is Embree's time over dao's)",
                    done.size() > 1 ? " (the round of the median ratio)" : "");
    return {{"dao_ms", daoMs},   {"dao_ms_median", daoMedianMs}, {"dao_mae", daoMae}, {"rays", rows}, {"equal_error_ms", equal},
            {"ratio", ratio},    {"rounds", roundRows},   {"time", time},      {"reference_rays", 1024},
            {"equal_error_at_fewest_rays", atFewest}};
}

namespace {

// The vertices whose error against brute force changed most from one frame to the next, largest
// first, with where they are in the last frame: where a person should look for the flicker.
nlohmann::json worstVertices(Renderer& renderer, const std::vector<float>& largest, const std::vector<float>& error) {
    constexpr size_t kWorst = 10;
    std::vector<uint32_t> order(largest.size());
    std::iota(order.begin(), order.end(), 0u);
    const size_t count = std::min(kWorst, order.size());
    std::partial_sort(order.begin(), order.begin() + std::ptrdiff_t(count), order.end(),
                      [&](uint32_t a, uint32_t b) { return largest[a] > largest[b] || (largest[a] == largest[b] && a < b); });
    const std::vector<glm::vec4> positions = renderer.refinedPositions();
    const std::vector<shader::Disk> disks = renderer.disks();
    nlohmann::json out = nlohmann::json::array();
    if (count > 0) std::printf("largest changes (vertex: position, normal, change, last error):\n");
    for (size_t i = 0; i < count; ++i) {
        const uint32_t v = order[i];
        const glm::vec3 p(positions[v]), n(disks[v].normal);
        std::printf("  %7u: (%.3f, %.3f, %.3f)  (%.2f, %.2f, %.2f)  %.4f  %+.4f\n", v, p.x, p.y, p.z, n.x, n.y, n.z,
                    largest[v], error[v]);
        out.push_back({{"vertex", v}, {"position", {p.x, p.y, p.z}}, {"normal", {n.x, n.y, n.z}},
                       {"change", largest[v]}, {"error", error[v]}});
    }
    return out;
}

// How much of the p99.9 a few vertices hold: for each share f, the p99.9 of the changes of every
// vertex but the f of them whose largest change is largest (ties by index). A tail that falls
// away when 5 % of the vertices leave lives at those vertices, and a setting given to them alone
// would remove it (docs/PERFORMANCE.md, session 23).
nlohmann::json withoutWorst(const std::vector<float>& changes, const std::vector<float>& largest) {
    const size_t vertices = largest.size();
    std::vector<uint32_t> order(vertices);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(),
              [&](uint32_t a, uint32_t b) { return largest[a] > largest[b] || (largest[a] == largest[b] && a < b); });
    nlohmann::json out = nlohmann::json::array();
    for (const double share : {0.01, 0.05}) {
        const size_t removed = std::min(vertices, size_t(std::ceil(share * double(vertices))));
        std::vector<char> gone(vertices, 0);
        for (size_t i = 0; i < removed; ++i) gone[order[i]] = 1;
        std::vector<float> kept;  // changes are stored step by step, vertex by vertex
        for (size_t i = 0; i < changes.size(); ++i)
            if (!gone[i % vertices]) kept.push_back(changes[i]);
        out.push_back({{"share", share}, {"vertices", removed}, {"p999", quantile(kept, 0.999)}});
    }
    return out;
}

}  // namespace

nlohmann::json popping(gpu::Context& context, const PreparedScene& s, const OcclusionSettings& settings, float time,
                       int steps, float dt) {
    Renderer renderer(context, s, 64, 64);
    OcclusionSettings brute = settings;
    brute.brute = true;
    // changes: |e(t) - e(t - dt)| per vertex and step, of the error e = hierarchy - brute force;
    // jumps: |e(t) - 2 e(t - dt) + e(t - 2 dt)|, which is O(dt^2) where e moves smoothly and keeps
    // the size of a step where it jumps, so it tells a pop from fast but smooth drift.
    std::vector<float> previous, beforePrevious, changes, jumps;
    std::vector<float> largest;  // per vertex, its largest change over the steps
    double differenceSum = 0.0, absoluteSum = 0.0, differenceMax = 0.0;  // of e, over vertices and frames
    size_t differenceCount = 0;
    for (int k = 0; k <= steps; ++k) {
        const float t = time + float(k) * dt;
        renderer.render(frameAt(s, t, settings));
        renderer.checkWalksComplete();
        std::vector<float> difference = accessibilityOf(renderer);
        renderer.render(frameAt(s, t, brute));
        renderer.checkWalksComplete();
        const std::vector<float> exact = accessibilityOf(renderer);
        for (size_t v = 0; v < difference.size(); ++v) {
            difference[v] -= exact[v];
            differenceSum += difference[v];
            absoluteSum += std::abs(difference[v]);
            differenceMax = std::max(differenceMax, double(std::abs(difference[v])));
        }
        differenceCount += difference.size();
        if (k > 0) {
            largest.resize(difference.size(), 0.0f);
            for (size_t v = 0; v < difference.size(); ++v) {
                changes.push_back(std::abs(difference[v] - previous[v]));
                largest[v] = std::max(largest[v], changes.back());
            }
        }
        if (k > 1)
            for (size_t v = 0; v < difference.size(); ++v)
                jumps.push_back(std::abs(difference[v] - 2.0f * previous[v] + beforePrevious[v]));
        beforePrevious = std::move(previous);
        previous = std::move(difference);
        tool::progress("popping: frame " + std::to_string(k + 1) + "/" + std::to_string(steps + 1));
    }
    tool::endProgress();
    const nlohmann::json tail = withoutWorst(changes, largest);  // (before the quantiles reorder `changes`)
    const double p99 = quantile(changes, 0.99), p999 = quantile(changes, 0.999);
    const double most = changes.empty() ? 0.0 : *std::max_element(changes.begin(), changes.end());
    const double jump999 = quantile(jumps, 0.999);
    const double jumpMax = jumps.empty() ? 0.0 : *std::max_element(jumps.begin(), jumps.end());
    std::printf("popping over %d steps of %.4f s: frame-to-frame change of (hierarchy - brute): p99 %.4f  p99.9 %.4f  "
                "max %.4f; second difference (jumps): p99.9 %.4f  max %.4f\n",
                steps, dt, p99, p999, most, jump999, jumpMax);
    std::printf("p99.9 without the 1 %% / 5 %% of vertices whose change is largest: %.4f / %.4f\n",
                tail[0]["p999"].get<double>(), tail[1]["p999"].get<double>());
    const double count = double(std::max<size_t>(differenceCount, 1));
    const nlohmann::json difference = {{"mean", absoluteSum / count}, {"bias", differenceSum / count}, {"max", differenceMax}};
    std::printf("hierarchy - brute over the %d frames: mean |.| %.4f  bias %+.4f  max %.4f\n", steps + 1,
                absoluteSum / count, differenceSum / count, differenceMax);
    return {{"frames", steps}, {"dt", dt},           {"time", time},
            {"p99", p99},       {"p999", p999},       {"max", most},
            {"jumps_p999", jump999}, {"jumps_max", jumpMax}, {"difference", difference},
            {"without_worst", tail}, {"worst", worstVertices(renderer, largest, previous)}};
}

}  // namespace dao::bench
