// dao: the ray-traced accessibility reference (Embree 3) and the error statistics against it.
//
// One Embree scene holds every triangle (double-sided: Embree is built without back-face culling).
// Each vertex shoots options.rays occlusion rays in packets of 16; the directions are one Hammersley
// point set, shifted per vertex by a Cranley-Patterson rotation and mapped to the cosine-weighted
// hemisphere, so the estimate of A is the escaping fraction. A vertex's result depends only on its
// own inputs and the seed, so splitting the vertices over threads cannot change the output.
#include "dao/reference.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include <embree3/rtcore.h>

#include "dao/error.h"
#include "embree_tracing.h"

namespace dao {
namespace {

using namespace tracing;


// Everything a thread needs to trace vertices; read-only once built.
struct Tracer {
    RTCScene scene;
    const std::vector<glm::vec3>& positions;
    const std::vector<glm::vec3>& normals;
    const std::vector<glm::vec2>& points;  // the unrotated point set
    float offset;                          // absolute origin offset along the normal
    uint64_t seedHash;
    const std::vector<glm::vec3>& directions;  // fixed directions instead of the point set, if any

    // Accessibility of vertex i: the fraction of its rays that escape; `bent` (optional): the
    // normalised mean of their directions (the normal when none escapes).
    float vertex(size_t i, glm::vec3* bent = nullptr) const {
        const glm::vec3 p = positions[i];
        glm::dvec3 nd(normals[i]);
        const double length = std::sqrt(glm::dot(nd, nd));
        if (!isFinite(p) || !std::isfinite(length) || !(length > 0.0)) return 1.0f;
        const glm::vec3 n(nd / length);
        if (bent) *bent = n;
        glm::vec3 t, b;
        orthonormalBasis(n, t, b);

        // Cranley-Patterson rotation: 24 random bits each for the two coordinates.
        const uint64_t h = mix64(static_cast<uint64_t>(i) ^ seedHash);
        const glm::vec2 shift(static_cast<float>(h >> 40) * 0x1p-24f,
                              static_cast<float>((h >> 16) & 0xffffffu) * 0x1p-24f);

        // Packets of 16 rays (Embree traverses them together: they share the origin). Every lane is
        // initialised once, so a partial last packet hands Embree no uninitialised data.
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRay16 ray;  // RTC_ALIGN(64) in its declaration, as rtcOccluded16 requires
        alignas(64) int valid[kPacket];
        const glm::vec3 origin = p + offset * n;
        for (size_t j = 0; j < kPacket; ++j) {
            ray.org_x[j] = origin.x;
            ray.org_y[j] = origin.y;
            ray.org_z[j] = origin.z;
            ray.tnear[j] = 0.0f;
            ray.dir_x[j] = n.x;
            ray.dir_y[j] = n.y;
            ray.dir_z[j] = n.z;
            ray.time[j] = 0.0f;
            ray.tfar[j] = std::numeric_limits<float>::infinity();
            ray.mask[j] = 0xffffffffu;
            ray.id[j] = static_cast<unsigned>(j);
            ray.flags[j] = 0;
        }

        if (!directions.empty()) return weightedByDirections(n, ray, context, valid);
        const size_t rays = points.size();
        uint32_t escaped = 0;
        glm::vec3 escapedSum(0.0f);
        for (size_t first = 0; first < rays; first += kPacket) {
            const size_t lanes = std::min(kPacket, rays - first);
            for (size_t j = 0; j < kPacket; ++j) valid[j] = j < lanes ? -1 : 0;
            for (size_t j = 0; j < lanes; ++j) {
                glm::vec2 u = points[first + j] + shift;
                if (u.x >= 1.0f) u.x -= 1.0f;
                if (u.y >= 1.0f) u.y -= 1.0f;
                // Malley's method: uniform on the disk, lifted to the hemisphere, is cosine weighted.
                const glm::vec2 d = concentricDisk(u);
                const float z = std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y));
                const glm::vec3 w = d.x * t + d.y * b + z * n;
                ray.dir_x[j] = w.x;
                ray.dir_y[j] = w.y;
                ray.dir_z[j] = w.z;
                ray.tfar[j] = std::numeric_limits<float>::infinity();
            }
            rtcOccluded16(valid, scene, &context, &ray);
            for (size_t j = 0; j < lanes; ++j)
                if (ray.tfar[j] >= 0.0f) {  // Embree sets -inf on a hit
                    ++escaped;
                    escapedSum += glm::vec3(ray.dir_x[j], ray.dir_y[j], ray.dir_z[j]);
                }
        }
        if (bent && glm::length(escapedSum) > 0.0f) *bent = glm::normalize(escapedSum);
        return static_cast<float>(static_cast<double>(escaped) / static_cast<double>(points.size()));
    }

    // The fixed-direction estimate: sum of V max(0, n.d) / sum of max(0, n.d); 1 when no
    // direction lies above the surface. `ray` holds the origin in every lane.
    float weightedByDirections(const glm::vec3& n, RTCRay16& ray, RTCIntersectContext& context, int* valid) const {
        double visible = 0.0, total = 0.0;
        float weight[kPacket];
        for (size_t first = 0; first < directions.size(); first += kPacket) {
            const size_t lanes = std::min(kPacket, directions.size() - first);
            for (size_t j = 0; j < kPacket; ++j) {
                const glm::vec3 d = j < lanes ? directions[first + j] : n;
                weight[j] = j < lanes ? std::max(0.0f, glm::dot(n, d)) : 0.0f;
                valid[j] = weight[j] > 0.0f ? -1 : 0;
                ray.dir_x[j] = d.x;
                ray.dir_y[j] = d.y;
                ray.dir_z[j] = d.z;
                ray.tfar[j] = std::numeric_limits<float>::infinity();
            }
            rtcOccluded16(valid, scene, &context, &ray);
            for (size_t j = 0; j < lanes; ++j) {
                total += weight[j];
                if (valid[j] && ray.tfar[j] >= 0.0f) visible += weight[j];
            }
        }
        return total > 0.0 ? static_cast<float>(visible / total) : 1.0f;
    }
};

}  // namespace

std::vector<float> rayTracedAccessibility(const std::vector<glm::vec3>& positions,
                                          const std::vector<glm::vec3>& normals,
                                          const std::vector<uint32_t>& triangles,
                                          const ReferenceOptions& options) {
    if (normals.size() != positions.size())
        throw InputError("ray-traced reference: " + std::to_string(positions.size()) + " positions but " +
                         std::to_string(normals.size()) + " normals");
    if (triangles.size() % 3 != 0)
        throw InputError("ray-traced reference: " + std::to_string(triangles.size()) +
                         " triangle indices is not a multiple of 3");
    for (size_t k = 0; k < triangles.size(); ++k)
        if (triangles[k] >= positions.size())
            throw InputError("ray-traced reference: triangle " + std::to_string(k / 3) + " uses vertex " +
                             std::to_string(triangles[k]) + " of " + std::to_string(positions.size()));
    if (options.rays == 0 && options.directions.empty()) throw InputError("ray-traced reference: the ray count must be at least 1");
    if (!std::isfinite(options.offset) || options.offset < 0.0f)
        throw InputError("ray-traced reference: the ray offset must be finite and not negative, not " +
                         std::to_string(options.offset));

    const size_t count = positions.size();
    std::vector<float> result(count, 1.0f);
    if (options.progress) options.progress(0.0f);
    if (count == 0 || triangles.empty()) {
        if (options.progress) options.progress(1.0f);
        return result;
    }

    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    for (const glm::vec3& p : positions)
        if (isFinite(p)) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    const double diagonal = glm::all(glm::lessThanEqual(lo, hi)) ? glm::length(glm::dvec3(hi) - glm::dvec3(lo)) : 0;

    Device device;
    const ScenePtr scene = buildScene(device, positions, triangles);
    const std::vector<glm::vec2> points = hammersley(options.rays);
    const Tracer tracer{scene.get(), positions, normals, points, static_cast<float>(options.offset * diagonal),
                        mix64(options.seed), options.directions};

    if (options.bent) options.bent->assign(count, glm::vec3(0.0f));
    tracing::forEachVertex(count, options.progress, [&](size_t i) {
        result[i] = tracer.vertex(i, options.bent && options.directions.empty() ? &(*options.bent)[i] : nullptr);
    });
    if (options.progress) options.progress(1.0f);
    return result;
}

AccessibilityError compareAccessibility(const std::vector<float>& approx, const std::vector<float>& reference,
                                        const std::vector<uint8_t>& mask) {
    if (approx.size() != reference.size())
        throw InputError("accessibility comparison: " + std::to_string(approx.size()) + " values against " +
                         std::to_string(reference.size()) + " reference values");
    if (!mask.empty() && mask.size() != approx.size())
        throw InputError("accessibility comparison: a mask of " + std::to_string(mask.size()) + " entries for " +
                         std::to_string(approx.size()) + " values");

    std::vector<double> absolute;
    absolute.reserve(approx.size());
    double sumAbsolute = 0, sumSigned = 0, maxAbsolute = 0;
    bool finite = true;
    for (size_t i = 0; i < approx.size(); ++i) {
        if (!mask.empty() && mask[i] == 0) continue;
        const double d = static_cast<double>(approx[i]) - static_cast<double>(reference[i]);
        finite = finite && std::isfinite(d);
        absolute.push_back(std::fabs(d));
        sumAbsolute += std::fabs(d);
        sumSigned += d;
        maxAbsolute = std::max(maxAbsolute, std::fabs(d));
    }

    AccessibilityError e;
    e.count = absolute.size();
    if (e.count == 0) return e;
    if (!finite) {
        e.mae = e.p95 = e.bias = e.max = std::numeric_limits<double>::quiet_NaN();
        return e;
    }
    e.mae = sumAbsolute / static_cast<double>(e.count);
    e.bias = sumSigned / static_cast<double>(e.count);
    e.max = maxAbsolute;

    // Linear interpolation between the ranks around 0.95 * (count - 1).
    const double rank = 0.95 * static_cast<double>(e.count - 1);
    const size_t below = static_cast<size_t>(rank);
    const auto nth = absolute.begin() + static_cast<std::ptrdiff_t>(below);
    std::nth_element(absolute.begin(), nth, absolute.end());
    const double low = *nth;
    const double high = below + 1 < e.count ? *std::min_element(nth + 1, absolute.end()) : low;
    e.p95 = low + (rank - static_cast<double>(below)) * (high - low);
    return e;
}

}  // namespace dao
