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

namespace dao {
namespace {

constexpr float kPi = 3.14159265358979323846f;

// Vertices per work chunk. Chunks are dealt round-robin to the threads (thread t takes chunks t,
// t + T, t + 2T, ...): a static, deterministic split that still balances an uneven scene, where
// occluded regions cost more than open ones.
constexpr size_t kChunk = 64;

// Rays per rtcOccluded16 packet.
constexpr size_t kPacket = 16;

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

// An Embree device that remembers the first message its error callback received (the callback
// may run on Embree's own build threads, hence the mutex). check() turns a pending error into a
// DeviceError naming the step that failed.
class Device {
public:
    Device() {
        device_ = rtcNewDevice(nullptr);
        if (!device_)
            throw DeviceError(std::string("Embree: cannot create a device (") +
                              errorName(rtcGetDeviceError(nullptr)) + ")");
        rtcSetDeviceErrorFunction(device_, &Device::onError, this);
    }
    ~Device() { rtcReleaseDevice(device_); }
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    RTCDevice get() const { return device_; }

    void check(const char* step) {
        const RTCError code = rtcGetDeviceError(device_);
        std::lock_guard<std::mutex> lock(mutex_);
        if (code == RTC_ERROR_NONE && message_.empty()) return;
        std::string what = std::string("Embree: ") + step + " failed";
        if (code != RTC_ERROR_NONE) what += std::string(" (") + errorName(code) + ")";
        if (!message_.empty()) what += ": " + message_;
        throw DeviceError(what);
    }

private:
    static void onError(void* user, RTCError code, const char* text) {
        auto* self = static_cast<Device*>(user);
        std::lock_guard<std::mutex> lock(self->mutex_);
        if (self->message_.empty()) self->message_ = text && *text ? text : errorName(code);
    }

    RTCDevice device_ = nullptr;
    std::mutex mutex_;
    std::string message_;
};

struct SceneDeleter {
    void operator()(RTCScene scene) const { rtcReleaseScene(scene); }
};
using ScenePtr = std::unique_ptr<RTCSceneTy, SceneDeleter>;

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

// Everything a thread needs to trace vertices; read-only once built.
struct Tracer {
    RTCScene scene;
    const std::vector<glm::vec3>& positions;
    const std::vector<glm::vec3>& normals;
    const std::vector<glm::vec2>& points;  // the unrotated point set
    float offset;                          // absolute origin offset along the normal
    uint64_t seedHash;
    const std::vector<glm::vec3>& directions;  // fixed directions instead of the point set, if any

    // Accessibility of vertex i: the fraction of its rays that escape.
    float vertex(size_t i) const {
        const glm::vec3 p = positions[i];
        glm::dvec3 nd(normals[i]);
        const double length = std::sqrt(glm::dot(nd, nd));
        if (!isFinite(p) || !std::isfinite(length) || !(length > 0.0)) return 1.0f;
        const glm::vec3 n(nd / length);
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
            for (size_t j = 0; j < lanes; ++j) escaped += ray.tfar[j] >= 0.0f;  // Embree sets -inf on a hit
        }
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

    const size_t chunks = (count + kChunk - 1) / kChunk;
    const size_t threadCount = std::max<size_t>(1, std::min<size_t>(std::thread::hardware_concurrency(), chunks));
    std::atomic<bool> stop{false};

    // Thread t's share: chunks t, t + threadCount, ...; returns early once stop is raised.
    auto work = [&](size_t t, const std::function<void(float)>* progress) {
        const size_t own = (chunks - t + threadCount - 1) / threadCount;
        size_t done = 0, reported = 0;
        for (size_t c = t; c < chunks && !stop.load(std::memory_order_relaxed); c += threadCount) {
            const size_t end = std::min(count, (c + 1) * kChunk);
            for (size_t i = c * kChunk; i < end; ++i) result[i] = tracer.vertex(i);
            ++done;
            // At most about 256 reports, whatever the size.
            if (progress && (done - reported) * 256 >= own) {
                reported = done;
                (*progress)(static_cast<float>(static_cast<double>(done) / static_cast<double>(own)));
            }
        }
    };

    std::vector<std::thread> threads;
    std::exception_ptr failure;
    try {
        threads.reserve(threadCount - 1);
        for (size_t t = 1; t < threadCount; ++t) threads.emplace_back(work, t, nullptr);
        work(0, options.progress ? &options.progress : nullptr);  // the caller is thread 0
    } catch (...) {
        failure = std::current_exception();  // from progress, or from starting a thread
        stop = true;
    }
    for (std::thread& thread : threads) thread.join();
    if (failure) std::rethrow_exception(failure);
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
