// dao-bench's comparisons in one run: dao's per-frame AO work against Embree ray tracing at equal
// error (--versus-rays), and the temporal metric of the hierarchy against brute force (--popping).
#pragma once

#include <nlohmann/json.hpp>

#include "dao/prepared_scene.h"
#include "dao/renderer.h"

#include <vector>

namespace dao::bench {

/// dao's per-frame AO work on the frame at `time` (the median, and the fastest, over `frames`
/// after `warmup` of disks + refit + occlusion passes) and its MAE against a 1024-ray reference (seed 1), with that
/// reference and the posed, refined mesh it was traced on, for the comparisons of the same run.
struct DaoFrame {
    double ms = 0.0, mae = 0.0;
    double fastestMs = 0.0;  ///< the fastest of the frames, against Embree's fastest call
    std::vector<glm::vec3> positions, normals;
    std::vector<float> truth;
};
DaoFrame measureDao(gpu::Context& context, const PreparedScene& scene, const OcclusionSettings& settings, Timing timing,
                    float time, int frames, int warmup);

/// measureDao, then ray traces that mesh with Embree at 4, 8, ..., 1024 cosine rays per
/// vertex (another seed; BVH built in every call, as an animated mesh needs), timing each whole call
/// and measuring its MAE against the same reference. equal_error_ms interpolates Embree's time at
/// dao's MAE (log-log between the two ray counts around it; null when even 1024 rays are worse);
/// ratio = equal_error_ms / dao_ms. Both sides take their fastest run: Embree's time is the fastest
/// of at least 3 calls, dao_ms the fastest of its frames (the machine is shared, and a median
/// against a minimum would count its noise against dao alone); dao_ms_median says how far the
/// frames spread.
///
/// `rounds` > 1 repeats the comparison: each further round times dao's frames again (a new
/// renderer) and then Embree at the two ray counts around dao's MAE (whose MAEs do not change), so
/// that the two sides of a round are measured seconds apart on a machine whose speed drifts by
/// minutes. dao_ms, dao_ms_median, equal_error_ms and ratio are then those of the round with the
/// median ratio (the lower middle one of an even count), and `rounds` lists every round's
/// {dao_ms, equal_error_ms, ratio}, the first being the sweep's; `rays` is the first round's sweep.
/// Prints a table and returns the JSON `versus_rays` object: {dao_ms, dao_ms_median, dao_mae,
/// rays: [{rays, ms, mae}], equal_error_ms, ratio, rounds, time, reference_rays,
/// equal_error_at_fewest_rays (true: 4 rays already reach dao's MAE, the time is an upper bound)}.
/// Without an equal error (1024 rays worse than dao) there is one round and `rounds` is empty.
nlohmann::json versusRays(gpu::Context& context, const PreparedScene& scene, const OcclusionSettings& settings,
                          Timing timing, float time, int frames, int warmup, int rounds = 1);

/// Renders K + 1 frames at time, time + dt, ..., with the hierarchy and with brute force (same
/// settings otherwise). Per vertex and step, the change from one frame to the next of
/// (hierarchy - brute force): the part of the motion that only the hierarchy's level switches
/// cause. Also the second difference of (hierarchy - brute force) over three frames, which is
/// O(dt^2) where the error drifts smoothly and stays the size of a jump where it pops. Prints and
/// returns the JSON `popping` object: {frames: K, dt, time, p99, p999, max, jumps_p999, jumps_max,
/// difference, worst}. difference: how closely the hierarchy follows brute force, {mean, bias, max}
/// of |hierarchy - brute|, signed and absolute, over every vertex of the K + 1 frames (a hierarchy
/// that follows brute force closely pops less; docs/PERFORMANCE.md, session 17). worst: the 10
/// vertices whose change was largest, largest first, each {vertex, position, normal (in the last
/// frame), change (its largest), error (hierarchy - brute in the last frame)}.
nlohmann::json popping(gpu::Context& context, const PreparedScene& scene, const OcclusionSettings& settings, float time,
                       int steps, float dt);

}  // namespace dao::bench
