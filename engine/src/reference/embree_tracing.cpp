// dao: what the Embree references share (embree_tracing.h).
#include "embree_tracing.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <thread>
#include <utility>

namespace dao::tracing {

const char* errorName(RTCError code) {
    switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    }
    return "unrecognised error";
}

namespace {

// Van der Corput radical inverse in base 2: the bits of i mirrored about the binary point.
float radicalInverse2(uint32_t i) {
    i = (i << 16) | (i >> 16);
    i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
    i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
    i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
    i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
    return static_cast<float>(i >> 8) * 0x1p-24f;  // 24 bits: exact in a float, and < 1
}

// Spreads the low 32 bits of x to the even bit positions of the result.
uint64_t spreadBits(uint64_t x) {
    x &= 0xffffffffull;
    x = (x | (x << 16)) & 0x0000ffff0000ffffull;
    x = (x | (x << 8)) & 0x00ff00ff00ff00ffull;
    x = (x | (x << 4)) & 0x0f0f0f0f0f0f0f0full;
    x = (x | (x << 2)) & 0x3333333333333333ull;
    x = (x | (x << 1)) & 0x5555555555555555ull;
    return x;
}

}  // namespace

// The committed scene of all triangles (high-quality BVH, robust traversal so that rays do not
// slip through shared edges of a closed mesh).
ScenePtr buildScene(Device& device, const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& triangles) {
    ScenePtr scene(rtcNewScene(device.get()));
    device.check("rtcNewScene");
    rtcSetSceneFlags(scene.get(), RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene.get(), RTC_BUILD_QUALITY_HIGH);

    // Embree-allocated buffers rather than shared ones: Embree reads vertices with 16-byte loads and
    // needs padding past the last one, which a std::vector<glm::vec3> does not promise.
    RTCGeometry geometry = rtcNewGeometry(device.get(), RTC_GEOMETRY_TYPE_TRIANGLE);
    device.check("rtcNewGeometry");
    auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0,
                                                                  RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                                  positions.size()));
    auto* indices = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0,
                                                                    RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                                                    triangles.size() / 3));
    if (!vertices || !indices) {
        rtcReleaseGeometry(geometry);
        device.check("rtcSetNewGeometryBuffer");
        throw DeviceError("Embree: rtcSetNewGeometryBuffer returned no buffer");
    }
    for (size_t i = 0; i < positions.size(); ++i) {
        vertices[3 * i + 0] = positions[i].x;
        vertices[3 * i + 1] = positions[i].y;
        vertices[3 * i + 2] = positions[i].z;
    }
    std::copy(triangles.begin(), triangles.end(), indices);
    rtcCommitGeometry(geometry);
    rtcAttachGeometry(scene.get(), geometry);
    rtcReleaseGeometry(geometry);  // the scene holds its own reference
    device.check("building the triangle geometry");

    rtcCommitScene(scene.get());
    device.check("rtcCommitScene");
    return scene;
}

// splitmix64's finaliser: a bijective 64-bit mix, good enough to decorrelate nearby indices.
uint64_t mix64(uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
}

// The Hammersley set (i/n, radicalInverse2(i)) in [0,1)^2 (for n a power of two a (0,m,2)-net),
// listed in Morton (Z-curve) order of the points. The order does not change the estimate, but each
// run of 16 consecutive points then covers a compact patch of the square, so a ray packet is a
// narrow cone of directions: about 1.3x faster traversal than Hammersley order, 2x than single rays.
std::vector<glm::vec2> hammersley(uint32_t n) {
    std::vector<std::pair<uint64_t, glm::vec2>> keyed(n);
    for (uint32_t i = 0; i < n; ++i) {
        const glm::vec2 p(static_cast<float>(static_cast<double>(i) / n), radicalInverse2(i));
        const auto x = static_cast<uint64_t>(p.x * 0x1p24f), y = static_cast<uint64_t>(p.y * 0x1p24f);
        keyed[i] = {spreadBits(x) | (spreadBits(y) << 1), p};
    }
    // Stable, so that even equal keys (only possible beyond 2^24 points) keep a fixed order.
    std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<glm::vec2> points(n);
    for (uint32_t i = 0; i < n; ++i) points[i] = keyed[i].second;
    return points;
}

// Shirley-Chiu concentric map of [0,1]^2 onto the unit disk (area preserving, low distortion).
glm::vec2 concentricDisk(glm::vec2 u) {
    const float a = 2.0f * u.x - 1.0f, b = 2.0f * u.y - 1.0f;
    if (a == 0.0f && b == 0.0f) return glm::vec2(0.0f);
    float r, phi;
    if (std::fabs(a) > std::fabs(b)) {
        r = a;
        phi = (kPi / 4) * (b / a);
    } else {
        r = b;
        phi = (kPi / 2) - (kPi / 4) * (a / b);
    }
    return glm::vec2(r * std::cos(phi), r * std::sin(phi));
}

// Duff et al. 2017, "Building an Orthonormal Basis, Revisited": t, b with (t, b, n) orthonormal
// for a unit n, continuous everywhere except across n.z = 0 and without a singularity at n.z = -1.
void orthonormalBasis(const glm::vec3& n, glm::vec3& t, glm::vec3& b) {
    const float sign = std::copysign(1.0f, n.z);
    const float a = -1.0f / (sign + n.z);
    const float c = n.x * n.y * a;
    t = glm::vec3(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = glm::vec3(c, sign + n.y * n.y * a, -n.y);
}

bool isFinite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
void forEachVertex(size_t count, const std::function<void(float)>& progress, const std::function<void(size_t)>& vertex) {
    const size_t chunks = (count + kChunk - 1) / kChunk;
    const size_t threadCount = std::max<size_t>(1, std::min<size_t>(std::thread::hardware_concurrency(), chunks));
    std::atomic<bool> stop{false};

    // Thread t's share: chunks t, t + threadCount, ...; returns early once stop is raised.
    auto work = [&](size_t t, const std::function<void(float)>* report) {
        const size_t own = (chunks - t + threadCount - 1) / threadCount;
        size_t done = 0, reported = 0;
        for (size_t c = t; c < chunks && !stop.load(std::memory_order_relaxed); c += threadCount) {
            const size_t end = std::min(count, (c + 1) * kChunk);
            for (size_t i = c * kChunk; i < end; ++i) vertex(i);
            ++done;
            // At most about 256 reports, whatever the size.
            if (report && (done - reported) * 256 >= own) {
                reported = done;
                (*report)(static_cast<float>(static_cast<double>(done) / static_cast<double>(own)));
            }
        }
    };

    std::vector<std::thread> threads;
    std::exception_ptr failure;
    std::mutex failureMutex;
    // A worker's exception is kept (the first one) and stops the others.
    auto guarded = [&](size_t t, const std::function<void(float)>* report) {
        try {
            work(t, report);
        } catch (...) {
            std::lock_guard<std::mutex> lock(failureMutex);
            if (!failure) failure = std::current_exception();
            stop = true;
        }
    };
    try {
        threads.reserve(threadCount - 1);
        for (size_t t = 1; t < threadCount; ++t) threads.emplace_back(guarded, t, nullptr);
    } catch (...) {
        std::lock_guard<std::mutex> lock(failureMutex);
        if (!failure) failure = std::current_exception();  // starting a thread failed
        stop = true;
    }
    guarded(0, progress ? &progress : nullptr);  // the caller is thread 0
    for (std::thread& thread : threads) thread.join();
    if (failure) std::rethrow_exception(failure);
}

}  // namespace dao::tracing
