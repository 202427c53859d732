// dao: what every command-line tool shares: the exit codes of the contract, error reporting as
// one "error: ..." line, scene loading with the built-in default, and bounds over an animation.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "dao/geometry.h"
#include "dao/occlusion.h"
#include "dao/renderer.h"
#include "dao/scene.h"

namespace dao::tool {

enum ExitCode { kOk = 0, kBadInput = 1, kUsage = 2, kNoDevice = 3, kValidation = 4 };

/// Runs body() and maps exceptions to exit codes: InputError -> 1, DeviceError -> 3, anything else
/// -> 1, each printed as one line "error: <what>" on stderr. `cleanup` runs on every failure (it
/// removes partial outputs).
int run(const std::function<int()>& body, const std::function<void()>& cleanup = {});

/// Rewrites the terminal's progress line on stderr ("\rframe 3/24"); endProgress() ends it with a
/// newline. run() ends an open progress line before it prints an error, so "error:" starts a line.
void progress(const std::string& line);
void endProgress();

/// The model at `path`, or the built-in animated sample when path is empty.
Scene loadScene(const std::string& path);

/// Axis-aligned bounds of the posed cage over `samples` times spread across the animation (the
/// rest pose when animation < 0), so a fixed camera frames the whole clip. Open sheets (a ground
/// plane) are left out unless the scene has nothing else, so the camera frames the characters.
void animationBounds(const Scene& scene, const Cage& cage, int animation, int samples, glm::vec3& lo, glm::vec3& hi);

/// Poses of the clip at which buriedVertices is asked (a disk is dropped from the emitters only when
/// it is buried at all of them).
constexpr int kBuriedPoses = 8;

/// The disk hierarchy of the whole scene, built on the disks of the refined surface posed at the
/// start of the animation (the rest pose when there is none). Static meshes sit where their
/// nodes put them, so the hierarchy's clusters follow the scene's layout. With
/// settings.dropBuriedEmitters, the disks buried at every one of kBuriedPoses poses evenly spread
/// over the clip cast nothing.
Hierarchy buildSceneHierarchy(const Scene& scene, const Cage& cage, const Refinement& refinement, int animation,
                              const HierarchySettings& settings);

/// How a tool times the passes: "timestamps", "isolated", or "auto" = isolated on CPU devices
/// (lavapipe's timestamps miss compute work, so only separate submissions give true pass times)
/// and GPU timestamps elsewhere. Throws InputError on anything else.
Timing chooseTiming(const gpu::Context& context, const std::string& mode);

/// Parses "WxH" (e.g. 640x480). Throws InputError on anything else or sizes outside 1..16384.
void parseSize(const std::string& text, uint32_t& width, uint32_t& height);

}  // namespace dao::tool
