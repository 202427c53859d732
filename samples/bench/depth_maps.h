// dao-bench --method depthmaps: the seed thesis's outside-in baseline on the same device, beside
// dao's disks at equal error (the thesis's Table 1 with an error column).
#pragma once

#include <nlohmann/json.hpp>

#include "dao/prepared_scene.h"
#include "dao/renderer.h"

namespace dao::bench {

/// The thesis's Table 1 (GeForce 7): frames per second of its depth-map method at 32, 128, 512
/// and 2048 passes; 0 for any other count.
double thesisFps(uint32_t directions);

/// measureDao (versus.h) for the disks, then the frame at `time` with Method::DepthMaps at each of
/// `directions` (maps of `resolution` texels square): the per-frame AO work (disks + depth maps;
/// the median of `frames` after `warmup`, one frame without warm-up from 512 maps, which take
/// seconds on a CPU device) and its MAE against the same 1024-ray reference. equal_error_*: the
/// directions and time at which depth maps reach dao's MAE (log-log between the counts around it;
/// null when none does); ratio = equal_error_ms / dao_ms. Prints a table and returns the JSON
/// `depth_maps` object: {resolution, dao_ms, dao_mae, directions: [{directions, ms, fps, mae,
/// thesis_fps}], equal_error_directions, equal_error_ms, ratio, equal_error_at_fewest, time}.
nlohmann::json depthMaps(gpu::Context& context, const PreparedScene& scene, const OcclusionSettings& settings,
                         Timing timing, float time, const std::vector<uint32_t>& directions, uint32_t resolution,
                         int frames, int warmup);

}  // namespace dao::bench
