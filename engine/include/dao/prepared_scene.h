// dao: one way to set up a scene for rendering. A loaded Scene becomes a PreparedScene: the
// optional ground plane, the welded cage, its OpenSubdiv refinement, the disk hierarchy (with the
// facing and burial steps) and the bounds of the whole clip, built once in that order; every tool
// and test renders from one. Only the pose changes per frame: frameAt(t).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "dao/geometry.h"
#include "dao/occlusion.h"
#include "dao/renderer.h"
#include "dao/scene.h"

namespace dao {

/// Poses over the clip whose bounds frame the camera (PreparedScene::lo, hi).
constexpr int kBoundsPoses = 16;

/// Poses of the clip over which Renderer::calibrateDarkness takes each vertex's largest darkness.
constexpr int kDarknessPoses = 8;

/// Poses of the clip at which buriedVertices is asked (a disk is dropped from the emitters only when
/// it is buried at all of them).
constexpr int kBuriedPoses = 8;

struct SceneOptions {
    int subdiv = 1;              ///< OpenSubdiv level, 0 = the cage itself
    std::string animation;       ///< a clip by name or decimal index; "" = the first (findAnimation)
    HierarchySettings hierarchy;
    bool ground = false;         ///< add a ground plane under the clip's bounds (addGroundPlane)
};

struct PreparedScene {
    /// Builds everything; throws InputError (an unknown animation, a level too large, a topology
    /// OpenSubdiv refuses) with nothing half-built left to the caller.
    explicit PreparedScene(Scene scene, const SceneOptions& options = {});

    Scene scene;           ///< with the ground plane when asked for
    int animation = -1;    ///< -1: the rest pose (no clip)
    Cage cage;
    Refinement refinement;
    Hierarchy hierarchy;
    glm::vec3 lo{0.0f}, hi{0.0f};  ///< bounds of the posed bodies over the clip (animationBounds)
    double hierarchyMs = 0.0;      ///< host time of the facing, burial and hierarchy steps

    float start() const;  ///< the clip's first key time (0 without a clip)
    float end() const;
    /// The scene-wide joint palette at time t (t clamped to the clip).
    std::vector<glm::mat4> paletteAt(float t) const;
    /// The scene-wide morph weights at time t (sceneMorphWeights of poseMorphWeights).
    std::vector<float> morphWeightsAt(float t) const;
    /// The cage morphed and skinned on the CPU at time t (the reference of the skin pass).
    std::vector<glm::vec3> cageAt(float t) const;
    /// The inputs of the frame at time t: its palette, morph weights and a camera framing the clip's bounds at
    /// `aspect`; every other setting at its default.
    FrameInputs frameAt(float t, float aspect = 1.0f) const;
    /// A sphere (xyz centre, w radius) around the surface at time t (FrameInputs::boundingSphere).
    glm::vec4 boundingSphereAt(float t) const;
    /// The times of the poses the clip's darkness is taken at: kDarknessPoses times spread evenly
    /// over the clip, start + (end - start) (j + 1/2) / kDarknessPoses; the start alone without a
    /// clip (or with one of no length).
    std::vector<float> darknessTimes() const;
    /// The poses Renderer::calibrateDarkness takes: frameAt at each of darknessTimes().
    std::vector<FrameInputs> darknessPoses() const;
};

/// The clip's darkness on the CPU (computeDarkness at the cage posed at each of
/// scene.darknessTimes()): what Renderer::calibrateDarkness takes on the GPU, for the CPU
/// reference of a frame with OcclusionSettings::darkThreshold. Refits scene.hierarchy.
std::vector<float> computeDarkness(PreparedScene& scene);

/// The cage at time t of the animation (-1: rest pose): morphed, then skinned, on the CPU.
std::vector<glm::vec3> posedCage(const Scene& scene, const Cage& cage, int animation, float t);

/// Axis-aligned bounds of the posed cage over `samples` times spread across the animation (the
/// rest pose when animation < 0), so a fixed camera frames the whole clip. Open sheets (a ground
/// plane) are left out unless the scene has nothing else, so the camera frames the characters.
void animationBounds(const Scene& scene, const Cage& cage, int animation, int samples, glm::vec3& lo, glm::vec3& hi);

/// The disk hierarchy of the whole scene, built on the disks of the refined surface posed at the
/// start of the animation (the rest pose when there is none). Static meshes sit where their
/// nodes put them, so the hierarchy's clusters follow the scene's layout. With
/// settings.dropBuriedEmitters, the disks buried at every one of kBuriedPoses poses evenly spread
/// over the clip cast nothing.
Hierarchy buildSceneHierarchy(const Scene& scene, const Cage& cage, const Refinement& refinement, int animation,
                              const HierarchySettings& settings);

}  // namespace dao
