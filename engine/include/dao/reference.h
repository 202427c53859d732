// dao: the ray-traced ground truth (Embree 3) that every disk-based approximation is measured
// against, and the error statistics used to compare the two.
//
// Accessibility is the cosine-weighted visible fraction of a vertex's hemisphere (docs/ARCHITECTURE.md, "The method in one paragraph"):
// A = 1 - (1/pi) * integral over the hemisphere of V(p,w) (n.w) dw, so an unoccluded vertex has 1 and
// a fully enclosed one has 0. The reference estimates it with cosine-distributed rays: with that
// sampling density the estimate is simply the fraction of rays that escape.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

namespace dao {

struct ReferenceOptions {
    uint32_t rays = 1024;  // cosine-weighted rays per vertex
    float offset = 1e-4f;  // ray origin offset along the normal, as a fraction of the bounding-box diagonal
    uint32_t seed = 1;     // same seed + same input -> identical result (deterministic, whatever the thread count)
    /// When not empty: instead of cosine rays, one ray along each of these world-space unit
    /// directions, and accessibility = sum of V(p,d) max(0, n.d) / sum of max(0, n.d) (directions
    /// below the hemisphere do not count). The ray-traced twin of the depth-map method, whose maps
    /// look along the same directions (depthMapDirections in occlusion.h); `rays` is then unused.
    std::vector<glm::vec3> directions;
    /// When given (cosine rays only): per vertex the normalised mean direction of its escaping
    /// rays, the ray-traced bent normal (the normal where none escapes; zero for a vertex that
    /// has no valid normal or position).
    std::vector<glm::vec3>* bent = nullptr;
    std::function<void(float)> progress;  // optional, called with 0..1 now and then
};

/// Accessibility A = 1 - (1/pi) * integral of V(p,w) (n.w) dw at every vertex, estimated from
/// options.rays cosine-distributed rays over the hemisphere of normals[i] from positions[i]
/// (offset along the normal), against the triangles (double-sided, any hit occludes; rays have
/// unlimited length). Vertices with a zero normal get accessibility 1. Throws InputError if
/// sizes mismatch or an index is out of range.
///
/// positions, normals: one per vertex; normals need not be unit length (they are normalised).
/// triangles: 3 indices per triangle into positions; empty means nothing occludes (every vertex 1).
/// Returns one value per vertex in [0, 1], a multiple of 1/options.rays: the fraction of rays that
/// escape. Every vertex is a receiver whether or not a triangle uses it, so a point can be probed by
/// appending a vertex that no triangle references.
///
/// Details:
/// - The ray origin is positions[i] + offset * diagonal * n, with diagonal the length of the
///   bounding-box diagonal of the (finite) positions; rays start at t = 0 from there.
/// - Directions are a 2D low-discrepancy point set (Hammersley) of options.rays points, mapped to the
///   cosine-weighted hemisphere by Malley's method (concentric disk, then lift), with a per-vertex
///   Cranley-Patterson rotation hashed from (vertex index, seed): neighbouring vertices do not
///   share one pattern, and a vertex's result depends only on its inputs and the seed.
/// - A vertex whose normal is zero or not finite, or whose position is not finite, gets 1.
///   Triangles with a non-finite vertex never occlude (Embree ignores them).
/// - Work is split over std::thread::hardware_concurrency() threads; the calling thread takes a
///   share and is the only one that calls options.progress. An exception thrown by progress stops
///   the computation (the other threads are joined first) and propagates to the caller.
/// Throws InputError also when options.rays is 0 or options.offset is negative or not finite,
/// and DeviceError when Embree fails (device creation, scene build, out of memory).
std::vector<float> rayTracedAccessibility(const std::vector<glm::vec3>& positions,
                                          const std::vector<glm::vec3>& normals,
                                          const std::vector<uint32_t>& triangles,
                                          const ReferenceOptions& options = {});

/// One diffuse bounce, ray traced (Embree): the reference of dao's indirect light. At every vertex,
/// `rays` cosine-distributed rays (the same directions as rayTracedAccessibility); a ray that hits
/// a triangle brings the light that point reflects: its albedo (interpolated over the triangle)
/// times the environment light with its own ray-traced accessibility and bent normal
/// (`accessibility`, `bent`: per vertex, interpolated; environmentIrradiance in shared.h) plus the
/// key light (keyLightDirection) with a shadow ray towards it. A ray that escapes brings nothing.
/// The estimate is the mean over the rays, in the units of shared.h's directIrradiance: indirect
/// irradiance per vertex. A hit on a face's back side (by the triangle's winding) reflects nothing,
/// as dao's disks shine from their front faces only. Throws InputError on mismatched sizes or an
/// index out of range.
struct IndirectReferenceOptions {
    uint32_t rays = 256;
    float offset = 1e-4f;  ///< ray origin offset along the normal, times the bounding-box diagonal
    uint32_t seed = 1;
    std::function<void(float)> progress;
};
std::vector<glm::vec3> rayTracedIndirect(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                         const std::vector<uint32_t>& triangles, const std::vector<glm::vec3>& albedo,
                                         const std::vector<float>& accessibility, const std::vector<glm::vec3>& bent,
                                         const IndirectReferenceOptions& options = {});

/// Per channel: the mean absolute and mean signed error (approx - reference) of indirect
/// irradiance over the vertices, and the largest reference value of any channel (the scale the
/// errors are judged against).
struct IndirectError {
    glm::vec3 mae{0.0f}, bias{0.0f};
    float largest = 0.0f;
};
/// approx: rgb in xyz (Renderer::indirect()); reference: rayTracedIndirect. Throws InputError when
/// the sizes differ.
IndirectError compareIndirect(const std::vector<glm::vec4>& approx, const std::vector<glm::vec3>& reference);

struct AccessibilityError { double mae = 0, p95 = 0, bias = 0, max = 0; size_t count = 0; };

/// Mean absolute error, 95th percentile of |a - r|, mean signed error (a - r) and max, over
/// all vertices (or only those with mask[i] != 0 when mask is not empty).
///
/// max is the maximum of |a - r|. p95 interpolates linearly between the two nearest ranks of the
/// sorted |a - r| (position 0.95 * (count - 1), numpy's default), so a single value gives itself.
/// count is the number of vertices compared; with none, every statistic is 0. If any compared value
/// is NaN or infinite, mae, p95, bias and max are all NaN (a broken input is never averaged away).
/// Throws InputError if approx and reference differ in size, or mask is neither empty nor that size.
AccessibilityError compareAccessibility(const std::vector<float>& approx, const std::vector<float>& reference,
                                        const std::vector<uint8_t>& mask = {});

}  // namespace dao
