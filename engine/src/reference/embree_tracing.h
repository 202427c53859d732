// dao: what the Embree references (raytrace.cpp: accessibility; indirect_reference.cpp: one
// bounce of light) share: the device, the scene of all triangles, the ray directions, and the
// deterministic split of the vertices over threads. Internal to engine/src/reference.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <embree3/rtcore.h>
#include <glm/glm.hpp>

#include "dao/error.h"

namespace dao::tracing {

constexpr float kPi = 3.14159265358979323846f;

// Vertices per work chunk. Chunks are dealt round-robin to the threads (thread t takes chunks t,
// t + T, t + 2T, ...): a static, deterministic split that still balances an uneven scene, where
// occluded regions cost more than open ones.
constexpr size_t kChunk = 64;

// Rays per rtcOccluded16 packet.
constexpr size_t kPacket = 16;

const char* errorName(RTCError code);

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
ScenePtr buildScene(Device& device, const std::vector<glm::vec3>& positions, const std::vector<uint32_t>& triangles);

/// splitmix64's finaliser: a bijective 64-bit mix, good enough to decorrelate nearby indices.
uint64_t mix64(uint64_t x);

/// The Hammersley set of n points in [0,1)^2, in Morton order (raytrace.cpp says why).
std::vector<glm::vec2> hammersley(uint32_t n);

/// Shirley-Chiu concentric map of [0,1]^2 onto the unit disk.
glm::vec2 concentricDisk(glm::vec2 u);

/// t, b with (t, b, n) orthonormal for a unit n (Duff et al. 2017).
void orthonormalBasis(const glm::vec3& n, glm::vec3& t, glm::vec3& b);

bool isFinite(const glm::vec3& v);

/// Calls vertex(i) for every i < count, split over the hardware threads in chunks of kChunk
/// dealt round-robin (a static split: the result cannot depend on the thread count); the calling
/// thread takes a share and is the only one that calls progress (0..1, about 256 times). An
/// exception from progress or from vertex stops every thread and propagates after they joined.
void forEachVertex(size_t count, const std::function<void(float)>& progress, const std::function<void(size_t)>& vertex);

}  // namespace dao::tracing
