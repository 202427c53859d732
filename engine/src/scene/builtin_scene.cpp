// dao: the built-in animated sample (dao::builtinScene).
//
// A capsule-shaped tube of quads lies along +X above a ground grid. It is skinned to a chain of
// five joints along its axis and its one animation, "bend", curls the chain sideways over the
// floor and up over itself, so that parts of the tube shadow each other and the ground, then
// returns to the straight rest pose. Everything is computed from the constants below; there is no
// randomness, so every build produces bit-identical data.
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "dao/scene.h"
#include "procedural.h"

namespace dao {
namespace {

using procedural::kPi;
using procedural::radians;

// Tube: a cylinder of kCylinderRings rings, closed by hemispherical caps of kCapRings rings each
// plus one pole vertex (so the caps end in a fan of triangles and no position is repeated).
constexpr float kRadius = 0.25f;
constexpr float kLength = 2.4f;   // pole to pole
constexpr float kHeight = 0.35f;  // axis above the ground (bottom of the tube at 0.10)
constexpr int kSegments = 16;     // vertices around each ring
constexpr int kCylinderRings = 24;
constexpr int kCapRings = 3;

// Skeleton: joints on the axis, kJointSpacing apart, centred on the tube.
constexpr int kJoints = 5;
constexpr float kJointSpacing = 0.48f;
constexpr float kFirstJoint = -0.5f * kJointSpacing * (kJoints - 1);

// Ground: a flat grid of kGroundCells x kGroundCells quads, kGroundSize units on a side.
constexpr int kGroundCells = 20;
constexpr float kGroundSize = 6.0f;

// The "bend" animation: per key (one per second), per joint, a rotation about +Z (upward, the
// part beyond the joint rising) followed by one about the parent's +Y (sideways, sweeping over
// the floor), in degrees. Joint 0 carries the whole tube, so it turns only a little; the joints
// further along do the curling. The last key repeats the rest pose, so the clip loops. The values
// were tuned with the posed cage: the tube stays above the floor (lowest vertex y = 0.05) and
// parts of it that are far apart along the axis stay at least 0.59 apart axis to axis (more than
// the diameter 0.5) at every time, so it folds close over itself without passing through.
struct Bend {
    float side;
    float up;
};
constexpr int kKeys = 5;
constexpr Bend kBend[kKeys][kJoints] = {
    {{0, 0}, {0, 0}, {0, 0}, {0, 0}, {0, 0}},
    {{-20, 0}, {45, 0}, {70, 5}, {70, 10}, {45, 10}},       // curled sideways into a U on the floor
    {{0, 0}, {5, 40}, {5, 70}, {5, 65}, {5, 45}},           // curled up, the tip back over the body
    {{20, 0}, {-50, 10}, {-70, 30}, {-65, 30}, {-35, 20}},  // curled to the other side and up
    {{0, 0}, {0, 0}, {0, 0}, {0, 0}, {0, 0}},
};

float jointX(int k) { return kFirstJoint + kJointSpacing * float(k); }

// Each vertex blends the two joints whose axis positions bracket its own (linear "hat" weights
// peaking at each joint); beyond the end joints it follows them rigidly.
void jointWeights(float x, glm::uvec4& joints, glm::vec4& weights) {
    const float s = (x - kFirstJoint) / kJointSpacing;
    if (s <= 0.0f || s >= float(kJoints - 1)) {
        joints = glm::uvec4(s <= 0.0f ? 0u : uint32_t(kJoints - 1), 0, 0, 0);
        weights = glm::vec4(1, 0, 0, 0);
        return;
    }
    const int lower = int(std::floor(s));
    const float u = s - float(lower);
    joints = glm::uvec4(uint32_t(lower), u > 0.0f ? uint32_t(lower + 1) : 0u, 0, 0);
    weights = glm::vec4(1.0f - u, u, 0, 0);
}

Primitive makeTube() {
    // The profile's rings (procedural::Ring): position along the axis, radius, and the normal's
    // axial and radial components (the cap rings are on spheres, so the normal tilts outward).
    const float halfCylinder = 0.5f * kLength - kRadius;
    std::vector<procedural::Ring> rings;
    // Left cap from near the pole to just before the equator; phi is the angle from the pole.
    for (int k = 1; k <= kCapRings; ++k) {
        const float phi = 0.5f * kPi * float(k) / float(kCapRings + 1);
        rings.push_back({-halfCylinder - kRadius * std::cos(phi), kRadius * std::sin(phi), -std::cos(phi),
                         std::sin(phi)});
    }
    for (int k = 0; k < kCylinderRings; ++k) {
        const float x = -halfCylinder + 2.0f * halfCylinder * float(k) / float(kCylinderRings - 1);
        rings.push_back({x, kRadius, 0.0f, 1.0f});
    }
    for (int k = kCapRings; k >= 1; --k) {
        const float phi = 0.5f * kPi * float(k) / float(kCapRings + 1);
        rings.push_back(
            {halfCylinder + kRadius * std::cos(phi), kRadius * std::sin(phi), std::cos(phi), std::sin(phi)});
    }

    // Vertex 0 is the left pole, then the rings in order, then the right pole. The ring angle
    // theta runs from +Y towards +Z; the profile runs along +X, so the faces face outward.
    const procedural::RevolveFrame frame{glm::vec3(0.0f, kHeight, 0.0f), glm::vec3(1, 0, 0), glm::vec3(0, 1, 0),
                                         glm::vec3(0, 0, 1)};
    Primitive p = procedural::revolve(frame, -0.5f * kLength, rings, 0.5f * kLength, kSegments);
    p.baseColor = glm::vec4(1.0f, 0.45f, 0.12f, 1.0f);
    for (const glm::vec3& position : p.positions) {
        glm::uvec4 j;
        glm::vec4 w;
        jointWeights(position.x, j, w);
        p.joints.push_back(j);
        p.weights.push_back(w);
    }
    return p;
}

Primitive makeGround() {
    std::vector<float> coordinates;
    for (int i = 0; i <= kGroundCells; ++i) coordinates.push_back(kGroundSize * (float(i) / kGroundCells - 0.5f));
    Primitive p = procedural::gridPlane(coordinates, coordinates, 0.0f);
    p.baseColor = glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
    return p;
}

Animation makeBend(int firstJointNode) {
    Animation anim;
    anim.name = "bend";
    anim.start = 0.0f;
    anim.end = float(kKeys - 1);
    for (int k = 0; k < kJoints; ++k) {
        AnimationSampler s;
        s.interpolation = Interpolation::Linear;
        for (int key = 0; key < kKeys; ++key) {
            const Bend& b = kBend[key][k];
            const glm::quat q = glm::angleAxis(radians(b.side), glm::vec3(0, 1, 0)) *
                                glm::angleAxis(radians(b.up), glm::vec3(0, 0, 1));
            s.times.push_back(float(key));
            s.values.emplace_back(q.x, q.y, q.z, q.w);
        }
        anim.channels.push_back(
            AnimationChannel{firstJointNode + k, AnimationPath::Rotation, int(anim.samplers.size())});
        anim.samplers.push_back(std::move(s));
    }
    return anim;
}

}  // namespace

Scene builtinScene() {
    Scene scene;
    scene.name = "builtin";
    enum : int { kRoot, kGround, kTube, kJoint0 };

    scene.meshes.push_back(Mesh{"tube", {makeTube()}});
    scene.meshes.push_back(Mesh{"ground", {makeGround()}});

    scene.nodes.resize(size_t(kJoint0 + kJoints));
    scene.nodes[kRoot].name = "root";
    scene.nodes[kRoot].children = {kGround, kTube, kJoint0};
    scene.nodes[kGround].name = "ground";
    scene.nodes[kGround].mesh = 1;
    scene.nodes[kTube].name = "tube";
    scene.nodes[kTube].mesh = 0;
    scene.nodes[kTube].skin = 0;
    for (int n : {kGround, kTube, kJoint0}) scene.nodes[size_t(n)].parent = kRoot;

    Skin skin;
    skin.name = "chain";
    for (int k = 0; k < kJoints; ++k) {
        Node& joint = scene.nodes[size_t(kJoint0 + k)];
        joint.name = "joint" + std::to_string(k);
        // Joint 0 sits at the chain's start; each further joint is one spacing along +X of its
        // parent. The rest pose has no rotation, so the rest world matrix is a translation.
        joint.translation =
            k == 0 ? glm::vec3(kFirstJoint, kHeight, 0.0f) : glm::vec3(kJointSpacing, 0.0f, 0.0f);
        if (k > 0) joint.parent = kJoint0 + k - 1;
        if (k + 1 < kJoints) joint.children = {kJoint0 + k + 1};
        skin.joints.push_back(kJoint0 + k);
        skin.inverseBindMatrices.push_back(
            glm::translate(glm::mat4(1.0f), -glm::vec3(jointX(k), kHeight, 0.0f)));
    }
    scene.skins.push_back(std::move(skin));
    scene.animations.push_back(makeBend(kJoint0));
    scene.roots = {kRoot};
    return scene;
}

}  // namespace dao
