// dao-bench --roofline: where the occlusion pass stands against the plainest disk sum on the same
// device and on the CPU, in emitter evaluations per second.
#pragma once

#include <nlohmann/json.hpp>

#include "versus.h"

namespace dao::bench {

/// On the disks of the frame at `time`:
/// - walk: dao's occlusion pass 1 with fine receivers (evaluations counted by the walk, a near
///   leaf once) and `settings` otherwise;
/// - brute: the same with brute force (skipped above kRooflineBruteMax disks);
/// - direct and shared: the minimal disk-sum kernels of shaders/roofline.glsl (every receiver
///   against the first min(disks, kRooflineEmitterMax) emitters);
/// - native: the same disk sum in C++ (emitterShadow from shared.h) on 2 threads.
/// Each entry: {evaluations, ms, evals_per_s}; the GPU kernels are timed in their own submission,
/// median of `frames` runs. Also checks that the kernels' sums match the native ones (relative
/// 1e-3): max_relative_difference, and mean_shadow (the native sums' mean). Prints a table and
/// returns the JSON `roofline` object {disks, emitters, walk, brute, direct, shared, native,
/// max_relative_difference, mean_shadow}.
nlohmann::json roofline(gpu::Context& context, const PreparedScene& scene, const OcclusionSettings& settings,
                        float time, int frames);

constexpr uint32_t kRooflineEmitterMax = 32768;  ///< keeps the kernels under llvmpipe's loop limit
constexpr uint32_t kRooflineBruteMax = 15000;

}  // namespace dao::bench
