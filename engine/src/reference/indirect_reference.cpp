// dao: one diffuse bounce ray traced with Embree (rayTracedIndirect in reference.h), the reference
// of the indirect light.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "dao/error.h"
#include "dao/reference.h"
#include "embree_tracing.h"
#include "shared.h"

namespace dao {

namespace {

using namespace tracing;

template <class T>
T interpolate(const std::vector<T>& values, const uint32_t* corners, float u, float v) {
    return (1.0f - u - v) * values[corners[0]] + u * values[corners[1]] + v * values[corners[2]];
}

}  // namespace

std::vector<glm::vec3> rayTracedIndirect(const std::vector<glm::vec3>& positions, const std::vector<glm::vec3>& normals,
                                         const std::vector<uint32_t>& triangles, const std::vector<glm::vec3>& albedo,
                                         const std::vector<float>& accessibility, const std::vector<glm::vec3>& bent,
                                         const IndirectReferenceOptions& options) {
    const size_t count = positions.size();
    if (normals.size() != count || albedo.size() != count || accessibility.size() != count || bent.size() != count)
        throw InputError("ray-traced indirect light: " + std::to_string(count) +
                         " positions, but normals, albedo, accessibility and bent normals of other sizes");
    if (triangles.size() % 3 != 0)
        throw InputError("ray-traced indirect light: the triangle indices are not a multiple of 3");
    for (uint32_t k : triangles)
        if (k >= count) throw InputError("ray-traced indirect light: a triangle uses vertex " + std::to_string(k));
    if (options.rays == 0) throw InputError("ray-traced indirect light: the ray count must be at least 1");
    if (!std::isfinite(options.offset) || options.offset < 0.0f)
        throw InputError("ray-traced indirect light: the ray offset must be finite and not negative");
    std::vector<glm::vec3> result(count, glm::vec3(0.0f));
    if (count == 0 || triangles.empty()) return result;

    glm::vec3 lo(std::numeric_limits<float>::max()), hi(std::numeric_limits<float>::lowest());
    for (const glm::vec3& p : positions)
        if (isFinite(p)) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    const float offset = options.offset * (glm::all(glm::lessThanEqual(lo, hi)) ? glm::length(hi - lo) : 0.0f);
    Device device;
    const ScenePtr scene = buildScene(device, positions, triangles);
    const std::vector<glm::vec2> points = hammersley(options.rays);
    const uint64_t seedHash = mix64(options.seed);
    const glm::vec3 light = shader::keyLightDirection();

    // Whether a ray from `origin` along `direction` escapes; the hit otherwise.
    const auto trace = [&](glm::vec3 origin, glm::vec3 direction, RTCRayHit& rh) {
        rh.ray.org_x = origin.x;
        rh.ray.org_y = origin.y;
        rh.ray.org_z = origin.z;
        rh.ray.dir_x = direction.x;
        rh.ray.dir_y = direction.y;
        rh.ray.dir_z = direction.z;
        rh.ray.tnear = 0.0f;
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.time = 0.0f;
        rh.ray.mask = 0xffffffffu;
        rh.ray.id = 0;
        rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        rtcIntersect1(scene.get(), &context, &rh);
        return rh.hit.geomID == RTC_INVALID_GEOMETRY_ID;
    };

    forEachVertex(count, options.progress, [&](size_t i) {
        const glm::vec3 p = positions[i];
        const float length = glm::length(normals[i]);
        if (!isFinite(p) || !std::isfinite(length) || !(length > 0.0f)) return;
        const glm::vec3 n = normals[i] / length;
        glm::vec3 t, b;
        orthonormalBasis(n, t, b);
        const uint64_t h = mix64(static_cast<uint64_t>(i) ^ seedHash);
        const glm::vec2 shift(static_cast<float>(h >> 40) * 0x1p-24f, static_cast<float>((h >> 16) & 0xffffffu) * 0x1p-24f);
        const glm::vec3 origin = p + offset * n;
        glm::vec3 sum(0.0f);
        RTCRayHit rh;
        for (const glm::vec2& point : points) {
            glm::vec2 u = point + shift;
            if (u.x >= 1.0f) u.x -= 1.0f;
            if (u.y >= 1.0f) u.y -= 1.0f;
            const glm::vec2 d = concentricDisk(u);
            const glm::vec3 w = d.x * t + d.y * b + std::sqrt(std::max(0.0f, 1.0f - d.x * d.x - d.y * d.y)) * n;
            if (trace(origin, w, rh)) continue;
            const uint32_t* corners = &triangles[3 * size_t(rh.hit.primID)];
            const float hu = rh.hit.u, hv = rh.hit.v;
            // A face's back reflects nothing, as in dao (its disks shine from their front faces);
            // the side is the triangle's own (its winding), not the interpolated normal's.
            const glm::vec3 face = glm::cross(positions[corners[1]] - positions[corners[0]],
                                              positions[corners[2]] - positions[corners[0]]);
            if (!(glm::dot(face, w) < 0.0f)) continue;
            glm::vec3 hitNormal = interpolate(normals, corners, hu, hv);
            glm::vec3 hitBent = interpolate(bent, corners, hu, hv);
            if (glm::length(hitNormal) == 0.0f) continue;
            hitNormal = glm::normalize(hitNormal);
            hitBent = glm::length(hitBent) > 0.0f ? glm::normalize(hitBent) : hitNormal;
            const glm::vec3 hit = origin + rh.ray.tfar * w;
            const float cosine = glm::dot(hitNormal, light);
            float visible = 0.0f;
            if (cosine > 0.0f) visible = trace(hit + offset * glm::normalize(face), light, rh) ? 1.0f : 0.0f;
            const glm::vec3 irradiance = interpolate(accessibility, corners, hu, hv) * shader::environmentIrradiance(hitBent.y) +
                                         shader::keyIrradiance(cosine, visible);
            sum += interpolate(albedo, corners, hu, hv) * irradiance;
        }
        result[i] = sum / float(points.size());
    });
    return result;
}

IndirectError compareIndirect(const std::vector<glm::vec4>& approx, const std::vector<glm::vec3>& reference) {
    if (approx.size() != reference.size())
        throw InputError("indirect light comparison: " + std::to_string(approx.size()) + " values against " +
                         std::to_string(reference.size()));
    IndirectError e;
    glm::dvec3 absolute(0.0), signedSum(0.0);
    for (size_t i = 0; i < approx.size(); ++i) {
        const glm::dvec3 d = glm::dvec3(glm::vec3(approx[i])) - glm::dvec3(reference[i]);
        absolute += glm::abs(d);
        signedSum += d;
        e.largest = std::max({e.largest, reference[i].r, reference[i].g, reference[i].b});
    }
    if (!approx.empty()) {
        e.mae = glm::vec3(absolute / double(approx.size()));
        e.bias = glm::vec3(signedSum / double(approx.size()));
    }
    return e;
}

}  // namespace dao
