// dao-bench --method depthmaps: see depth_maps.h.
#include "depth_maps.h"

#include <cstdio>

#include "clock.h"
#include "dao/reference.h"
#include "tool.h"
#include "versus.h"

namespace dao::bench {

double thesisFps(uint32_t directions) {
    switch (directions) {
        case 32: return 9.17;
        case 128: return 2.20;
        case 512: return 0.55;
        case 2048: return 0.13;
        default: return 0.0;
    }
}

nlohmann::json depthMaps(gpu::Context& context, const PreparedScene& s, const OcclusionSettings& settings,
                         Timing timing, float time, const std::vector<uint32_t>& directions, uint32_t resolution,
                         int frames, int warmup) {
    const DaoFrame dao = measureDao(context, s, settings, timing, time, frames, warmup);
    Renderer renderer(context, s, 64, 64);
    FrameInputs in = s.frameAt(time);
    in.mode = DAO_MODE_AO;
    in.occlusion.method = Method::DepthMaps;
    in.occlusion.depthMapResolution = resolution;
    std::printf("depth maps (%u x %u texels) on %s; the thesis's Table 1 is on a GeForce 7\n", resolution, resolution,
                context.deviceName().c_str());
    std::printf("%10s %12s %8s %8s %12s\n", "directions", "ms", "fps", "MAE", "thesis fps");
    nlohmann::json rows = nlohmann::json::array();
    std::vector<double> counts, ms, mae;
    for (uint32_t n : directions) {
        in.occlusion.directions = n;
        const bool slow = n >= 512;
        std::vector<double> aoMs;
        for (int f = 0; f < (slow ? 1 : warmup + frames); ++f) {
            renderer.render(in, timing);
            if (!slow && f < warmup) continue;
            double frame = 0.0;  // the per-frame AO work: disks and the depth maps
            for (const auto& p : renderer.passTimes())
                if (p.name == "disks" || p.name == "depthmaps") frame += p.milliseconds;
            aoMs.push_back(frame);
            tool::progress("depth maps: " + std::to_string(n) + " directions, frame " + std::to_string(aoMs.size()));
        }
        tool::endProgress();
        std::vector<float> a;
        for (const shader::Occlusion& o : renderer.occlusion()) a.push_back(o.bentAccessibility.w);
        counts.push_back(n);
        ms.push_back(median(aoMs));
        mae.push_back(compareAccessibility(a, dao.truth).mae);
        const double fps = 1000.0 / std::max(ms.back(), 1e-6);
        rows.push_back({{"directions", n}, {"ms", ms.back()}, {"fps", fps}, {"mae", mae.back()}, {"thesis_fps", thesisFps(n)}});
        std::printf("%10u %12.2f %8.2f %8.4f %12s\n", n, ms.back(), fps, mae.back(),
                    thesisFps(n) > 0.0 ? std::to_string(thesisFps(n)).substr(0, 4).c_str() : "-");
    }
    const EqualError at = equalError(counts, ms, mae, dao.mae);
    nlohmann::json equalMs = nullptr, equalDirections = nullptr, ratio = nullptr;
    if (at.cost) {
        equalMs = *at.cost;
        equalDirections = at.step;
        ratio = *at.cost / std::max(dao.ms, 1e-6);
        std::printf("depth maps reach dao's MAE %.4f at about %.0f directions in %.1f ms%s: dao's disks (%.2f ms) are %.1fx %s\n",
                    dao.mae, at.step, *at.cost, at.atFirst ? " (already at the fewest)" : "", dao.ms, ratio.get<double>(),
                    ratio.get<double>() >= 1.0 ? "faster" : "slower");
    } else {
        std::printf("depth maps do not reach dao's MAE %.4f with %u directions\n", dao.mae, directions.back());
    }
    return {{"resolution", resolution},     {"dao_ms", dao.ms},       {"dao_mae", dao.mae},
            {"directions", rows},           {"equal_error_directions", equalDirections},
            {"equal_error_ms", equalMs},    {"ratio", ratio},         {"equal_error_at_fewest", at.atFirst},
            {"time", time},                 {"reference_rays", 1024}};
}

}  // namespace dao::bench
