// The one scene setup: ground plane, cage, refinement, hierarchy and bounds (prepared_scene.h).
#include "dao/prepared_scene.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "dao/error.h"

namespace dao {

PreparedScene::PreparedScene(Scene loaded, const SceneOptions& options) : scene(std::move(loaded)) {
    animation = findAnimation(scene, options.animation);
    if (options.ground) {
        animationBounds(scene, buildCage(scene), animation, kBoundsPoses, lo, hi);
        addGroundPlane(scene, lo, hi);
    }
    cage = buildCage(scene);
    refinement = buildRefinement(cage, options.subdiv);
    // Closed bodies are drawn with back faces culled (their orientation judged in the first pose).
    splitClosedDraws(refinement, applyStencils(refinement, posedCage(scene, cage, animation, start())));
    animationBounds(scene, cage, animation, kBoundsPoses, lo, hi);
    const auto t0 = std::chrono::steady_clock::now();
    hierarchy = buildSceneHierarchy(scene, cage, refinement, animation, options.hierarchy);
    hierarchyMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

float PreparedScene::start() const { return animation >= 0 ? scene.animations[size_t(animation)].start : 0.0f; }

float PreparedScene::end() const { return animation >= 0 ? scene.animations[size_t(animation)].end : 0.0f; }

std::vector<glm::mat4> PreparedScene::paletteAt(float t) const {
    return scenePalette(scene, cage, poseNodes(scene, animation, t));
}

std::vector<float> PreparedScene::morphWeightsAt(float t) const {
    return sceneMorphWeights(cage, poseMorphWeights(scene, animation, t));
}

std::vector<glm::vec3> PreparedScene::cageAt(float t) const { return posedCage(scene, cage, animation, t); }

FrameInputs PreparedScene::frameAt(float t, float aspect) const {
    FrameInputs in;
    in.palette = paletteAt(t);
    in.morphWeights = morphWeightsAt(t);
    in.camera = frameBounds(lo, hi, aspect);
    in.boundingSphere = boundingSphereAt(t);
    return in;
}

std::vector<float> PreparedScene::darknessTimes() const {
    const float first = start(), last = end();
    if (animation < 0 || !(last > first)) return {first};
    std::vector<float> times;
    for (int j = 0; j < kDarknessPoses; ++j) times.push_back(first + (last - first) * (float(j) + 0.5f) / float(kDarknessPoses));
    return times;
}

std::vector<FrameInputs> PreparedScene::darknessPoses() const {
    std::vector<FrameInputs> poses;
    for (float t : darknessTimes()) poses.push_back(frameAt(t));
    return poses;
}

std::vector<float> computeDarkness(PreparedScene& scene) {
    std::vector<std::vector<glm::vec3>> cages;
    for (float t : scene.darknessTimes()) cages.push_back(scene.cageAt(t));
    return computeDarkness(scene.hierarchy, scene.refinement, cages);
}

glm::vec4 PreparedScene::boundingSphereAt(float t) const {
    // The refined surface lies in the convex hull of the posed cage, so in any sphere around it.
    const std::vector<glm::vec3> posed = cageAt(t);
    glm::vec3 low(INFINITY), high(-INFINITY);
    for (const glm::vec3& p : posed) {
        low = glm::min(low, p);
        high = glm::max(high, p);
    }
    const glm::vec3 centre = 0.5f * (low + high);
    float radius = 0.0f;
    for (const glm::vec3& p : posed) radius = std::max(radius, glm::length(p - centre));
    return glm::vec4(centre, std::max(radius * 1.001f, 1e-6f));
}

std::vector<glm::vec3> posedCage(const Scene& scene, const Cage& cage, int animation, float t) {
    return skinCage(cage, scenePalette(scene, cage, poseNodes(scene, animation, t)),
                    sceneMorphWeights(cage, poseMorphWeights(scene, animation, t)));
}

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
        const std::vector<glm::vec3> posed = posedCage(scene, cage, animation, t);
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
    const std::vector<glm::vec3> posed = posedCage(scene, cage, animation, start);
    // Buried throughout the clip: inside another body at every one of kBuriedPoses poses from
    // start to end (a finger base that leaves the palm as the finger bends must keep casting).
    std::vector<uint8_t> buried;
    if (settings.dropBuriedEmitters) {
        const float end = animation >= 0 ? scene.animations[animation].end : start;
        const int poses = animation >= 0 && end > start ? kBuriedPoses : 1;
        for (int k = 0; k < poses; ++k) {
            const float t = poses == 1 ? start : start + (end - start) * float(k) / float(poses - 1);
            buried = buriedVertices(
                cage, refinement, k == 0 ? posed : posedCage(scene, cage, animation, t),
                buried);  // from the second pose on, only the vertices buried so far
            if (std::find(buried.begin(), buried.end(), 1) == buried.end()) break;
        }
    }
    return buildHierarchy(computeDisks(refinement, applyStencils(refinement, posed)), settings, refinement.openSheet, buried);
}

}  // namespace dao
