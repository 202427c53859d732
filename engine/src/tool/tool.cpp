// Shared plumbing of the command-line tools.
#include "dao/tool.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>

#include "dao/error.h"

namespace dao::tool {

namespace {
bool progressOpen = false;
}

void progress(const std::string& line) {
    std::fprintf(stderr, "\r%s", line.c_str());
    std::fflush(stderr);
    progressOpen = true;
}

void endProgress() {
    if (progressOpen) std::fputc('\n', stderr);
    progressOpen = false;
}

int run(const std::function<int()>& body, const std::function<void()>& cleanup) {
    auto fail = [&](const char* what, int code) {
        endProgress();
        if (cleanup) cleanup();
        std::fprintf(stderr, "error: %s\n", what);
        return code;
    };
    try {
        return body();
    } catch (const InputError& e) {
        return fail(e.what(), kBadInput);
    } catch (const DeviceError& e) {
        return fail(e.what(), kNoDevice);
    } catch (const std::bad_alloc&) {
        return fail("out of memory", kBadInput);
    } catch (const std::exception& e) {
        return fail(e.what(), kBadInput);
    }
}

Scene loadScene(const std::string& path) { return path.empty() ? builtinScene() : loadGltf(path); }

void animationBounds(const Scene& scene, const Cage& cage, int animation, int samples, glm::vec3& lo,
                     glm::vec3& hi) {
    lo = glm::vec3(INFINITY);
    hi = glm::vec3(-INFINITY);
    const float start = animation >= 0 ? scene.animations[animation].start : 0.0f;
    const float end = animation >= 0 ? scene.animations[animation].end : 0.0f;
    const int n = animation >= 0 ? std::max(samples, 1) : 1;
    std::vector<uint8_t> framed = openSheetVertices(cage);
    for (uint8_t& f : framed) f = f ? 0 : 1;  // frame the bodies, not the floors
    if (std::find(framed.begin(), framed.end(), 1) == framed.end()) std::fill(framed.begin(), framed.end(), 1);
    for (int s = 0; s < n; ++s) {
        const float t = n == 1 ? start : start + (end - start) * float(s) / float(n - 1);
        const std::vector<glm::mat4> world = poseNodes(scene, animation, t);
        const std::vector<glm::vec3> posed = skinCage(cage, scenePalette(scene, cage, world));
        for (size_t i = 0; i < posed.size(); ++i) {
            const glm::vec3 p = posed[i];
            if (!framed[i] || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
    }
    if (!(lo.x <= hi.x)) throw InputError("the posed scene has no finite vertex");
}

Hierarchy buildSceneHierarchy(const Scene& scene, const Cage& cage, const Refinement& refinement, int animation,
                              const HierarchySettings& settings) {
    const float start = animation >= 0 ? scene.animations[animation].start : 0.0f;
    const std::vector<glm::vec3> posed = skinCage(cage, scenePalette(scene, cage, poseNodes(scene, animation, start)));
    // Buried throughout the clip: inside another body at every one of kBuriedPoses poses from
    // start to end (a finger base that leaves the palm as the finger bends must keep casting).
    std::vector<uint8_t> buried;
    if (settings.dropBuriedEmitters) {
        const float end = animation >= 0 ? scene.animations[animation].end : start;
        const int poses = animation >= 0 && end > start ? kBuriedPoses : 1;
        for (int k = 0; k < poses; ++k) {
            const float t = poses == 1 ? start : start + (end - start) * float(k) / float(poses - 1);
            buried = buriedVertices(
                cage, refinement, k == 0 ? posed : skinCage(cage, scenePalette(scene, cage, poseNodes(scene, animation, t))),
                buried);  // from the second pose on, only the vertices buried so far
            if (std::find(buried.begin(), buried.end(), 1) == buried.end()) break;
        }
    }
    return buildHierarchy(computeDisks(refinement, applyStencils(refinement, posed)), settings, refinement.openSheet, buried);
}

void parseSize(const std::string& text, uint32_t& width, uint32_t& height) {
    unsigned w = 0, h = 0;
    char x = 0, extra = 0;
    if (std::sscanf(text.c_str(), "%u%c%u%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w < 1 ||
        h < 1 || w > 16384 || h > 16384)
        throw InputError("--size " + text + ": expected WxH with 1 <= W, H <= 16384, e.g. 640x480");
    width = w;
    height = h;
}

Timing chooseTiming(const gpu::Context& context, const std::string& mode) {
    const bool timestamps = gpu::Timestamps::available(context);
    if (mode == "timestamps" && !timestamps)
        throw InputError("--timing timestamps: " + context.deviceName() +
                         " cannot time work on its queue (no timestamps); use --timing isolated");
    if (mode == "timestamps") return Timing::GpuTimestamps;
    if (mode == "isolated") return Timing::Isolated;
    if (mode != "auto") throw InputError("--timing " + mode + ": expected auto, timestamps or isolated");
    // auto: CPU devices' timestamps miss compute work (lavapipe), and some devices have none.
    return context.properties.deviceType == VK_PHYSICAL_DEVICE_TYPE_CPU || !timestamps ? Timing::Isolated
                                                                                        : Timing::GpuTimestamps;
}

}  // namespace dao::tool
