// dao: the built-in scenes by name (dao::builtinScene(name)) and dao::addGroundPlane.
//
//   tube          builtin_scene.cpp: the skinned tube that folds over itself above a ground grid.
//   sphere-plane  a static sphere over a large plane: the exact case A = 1 - R^2 / h^2 under it.
//   merged-sphere-plane  the sphere-plane scene in one primitive, as exporters merge meshes.
//   open-tube     a static open pipe lying over a large plane (a body with a far side, but open).
//   ball-bowl     a static ball resting in a thick-walled hemispherical bowl on a ground plane.
//   hand          a skinned hand whose four fingers curl onto the palm and open again.
//   bleeding      a white ball on a red floor beside a green wall: colour bleeding (--indirect).
//
// Everything is computed from the constants below with the builders of procedural.h; there is no
// randomness, so every build produces bit-identical data. Closed surfaces are welded manifolds
// that wind counter-clockwise seen from outside; the grounds are open grids facing +y. Units are
// arbitrary (the pipeline is scale invariant); y is up, as in glTF.
#include <algorithm>
#include <cmath>

#include "dao/error.h"
#include "dao/scene.h"
#include "procedural.h"

namespace dao {
namespace {

using procedural::kPi;
using procedural::radians;

const glm::vec4 kGroundColor(0.8f, 0.8f, 0.8f, 1.0f);

// A cube sphere: bandCells cells from the middle of each cube face to its edge, so 2 * bandCells
// quads along each edge of the cube. Its lowest vertex is exactly centre - (0, radius, 0).
Primitive cubeSphere(glm::vec3 centre, float radius, int bandCells) {
    const std::vector<procedural::AxisSample> axis = procedural::roundedAxis({0.0f}, bandCells);
    return procedural::roundedBox(centre, radius, axis, axis, axis);
}

Primitive coloured(Primitive p, glm::vec4 color) {
    p.baseColor = color;
    return p;
}

// A static scene: every mesh under one root node, one instance each.
Scene staticScene(const std::string& name, std::vector<Mesh> meshes) {
    Scene scene;
    scene.name = name;
    scene.nodes.resize(meshes.size() + 1);
    scene.nodes[0].name = "root";
    for (size_t m = 0; m < meshes.size(); ++m) {
        Node& node = scene.nodes[m + 1];
        node.name = meshes[m].name;
        node.parent = 0;
        node.mesh = int(m);
        scene.nodes[0].children.push_back(int(m + 1));
    }
    scene.meshes = std::move(meshes);
    scene.roots = {0};
    return scene;
}

// ---------------------------------------------------------------------------------------------
// sphere-plane: radius kSphereRadius at centre height kSphereHeight = 2 R, so the plane point
// under it has accessibility 1 - R^2 / h^2 = 0.75. The plane's grid has a vertex at the origin and
// cells that grow by kPlaneGrowth outward from 0.066 (0.13 R) there to 2.7 at its edges, 24 R
// from the centre, far enough that the edges do not matter. The sphere's cage vertices lie on the
// sphere; Catmull-Clark shrinks it slightly (radius 0.4972 to 0.4978 at level 3), which raises
// the exact value on the subdivided surface to about 1 - 0.4975^2 = 0.7525.

constexpr float kSphereRadius = 0.5f;
constexpr float kSphereHeight = 1.0f;
constexpr int kSphereBandCells = 6;  // 12 x 12 quads per cube face: 866 vertices
constexpr float kPlaneHalfSize = 12.0f;
constexpr int kPlaneCells = 16;      // per half axis: 33 x 33 vertices
constexpr float kPlaneGrowth = 1.28f;

Scene spherePlane() {
    const std::vector<float> axis = procedural::gradedAxis(kPlaneHalfSize, kPlaneCells, kPlaneGrowth);
    std::vector<Mesh> meshes;
    meshes.push_back(Mesh{"ground", {coloured(procedural::gridPlane(axis, axis, 0.0f), kGroundColor)}});
    meshes.push_back(Mesh{"sphere", {coloured(cubeSphere(glm::vec3(0.0f, kSphereHeight, 0.0f), kSphereRadius,
                                                          kSphereBandCells),
                                               glm::vec4(0.55f, 0.7f, 0.95f, 1.0f))}});
    return staticScene("sphere-plane", std::move(meshes));
}

// merged-sphere-plane: the same sphere and plane as one primitive of one mesh. The facing rule
// has to tell the closed sphere (its back faces cast) from the open plane (both faces cast) within
// the primitive; under the sphere the value is the same 0.75.
Scene mergedSpherePlane() {
    const std::vector<float> axis = procedural::gradedAxis(kPlaneHalfSize, kPlaneCells, kPlaneGrowth);
    Primitive merged = procedural::mergePrimitives(
        coloured(procedural::gridPlane(axis, axis, 0.0f), kGroundColor),
        cubeSphere(glm::vec3(0.0f, kSphereHeight, 0.0f), kSphereRadius, kSphereBandCells));
    std::vector<Mesh> meshes;
    meshes.push_back(Mesh{"sphere and ground", {std::move(merged)}});
    return staticScene("merged-sphere-plane", std::move(meshes));
}

// ---------------------------------------------------------------------------------------------
// open-tube: a pipe without caps, radius kSphereRadius, its axis along x at height kSphereHeight,
// kTubeLength long, over the sphere-plane scene's ground. It is open, yet it has a far side: a ray
// from the ground under it passes through both walls, so it must cast from its back faces only.
// Under the middle of an infinitely long pipe the accessibility would be 1 - R / h = 0.5; the
// finite pipe lets in a little more (the ray-traced reference is the check).

constexpr float kTubeLength = 4.0f;
constexpr int kTubeRings = 16;
constexpr int kTubeSegments = 24;

Scene openTube() {
    const std::vector<float> axis = procedural::gradedAxis(kPlaneHalfSize, kPlaneCells, kPlaneGrowth);
    const procedural::RevolveFrame frame{glm::vec3(-0.5f * kTubeLength, kSphereHeight, 0.0f), glm::vec3(1, 0, 0),
                                         glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};
    std::vector<Mesh> meshes;
    meshes.push_back(Mesh{"ground", {coloured(procedural::gridPlane(axis, axis, 0.0f), kGroundColor)}});
    meshes.push_back(Mesh{"pipe", {coloured(procedural::openTube(frame, kTubeLength, kSphereRadius, kTubeRings, kTubeSegments),
                                            glm::vec4(0.9f, 0.6f, 0.35f, 1.0f))}});
    return staticScene("open-tube", std::move(meshes));
}

// ---------------------------------------------------------------------------------------------
// ball-bowl: a hemispherical bowl, open side up, with outer radius kBowlOuter and wall thickness
// kBowlOuter - kBowlInner, the two walls joined by a half-torus rim. It rests on its outer pole,
// kRestGap above the ground, and the ball rests on its inner pole, kRestGap above it: tight
// contact that never makes two surfaces share a point (coincident disks have no direction).

constexpr float kBowlOuter = 1.0f;
constexpr float kBowlInner = 0.92f;
constexpr float kBallRadius = 0.6f;
constexpr float kRestGap = 0.002f;
constexpr int kBowlSegments = 32;
constexpr int kOuterRings = 10;        // equal steps of 9 degrees from the outer pole to the rim
constexpr int kRimCells = 4;           // steps of 45 degrees over the rim
constexpr int kInnerRings = 12;        // from the rim down towards the inner pole ...
constexpr float kInnerGrading = 1.3f;  // ... at angles 90 deg * (k / kInnerRings)^1.3: finer at the contact
constexpr int kBallBandCells = 5;      // 602 vertices
constexpr float kBowlGroundHalfSize = 5.0f;
constexpr int kBowlGroundCells = 11;   // per half axis: 23 x 23 vertices
constexpr float kBowlGroundGrowth = 1.25f;

Primitive makeBowl() {
    // The profile in (axial = height, radial) from the outer pole up the outer wall, over the rim
    // and down the inner wall to the inner pole. phi is the angle from the bowl's downward axis,
    // seen from the centre C of both hemispheres (on the axis at height kRestGap + kBowlOuter).
    const float centre = kRestGap + kBowlOuter;
    std::vector<procedural::Ring> rings;
    for (int k = 1; k <= kOuterRings; ++k) {
        const float phi = 0.5f * kPi * float(k) / float(kOuterRings);
        rings.push_back({centre - kBowlOuter * std::cos(phi), kBowlOuter * std::sin(phi), -std::cos(phi),
                         std::sin(phi)});
    }
    // Rim: a half circle around the wall's mid line at the top; alpha runs from the outward
    // radial direction over the top to the inward one. Its end points are the walls' top rings.
    const float rimRadius = 0.5f * (kBowlOuter - kBowlInner), rimMiddle = 0.5f * (kBowlOuter + kBowlInner);
    for (int k = 1; k < kRimCells; ++k) {
        const float alpha = kPi * float(k) / float(kRimCells);
        rings.push_back({centre + rimRadius * std::sin(alpha), rimMiddle + rimRadius * std::cos(alpha),
                         std::sin(alpha), std::cos(alpha)});
    }
    // Inner wall: its normal points at C, into the bowl.
    for (int k = kInnerRings; k >= 1; --k) {
        const float phi = 0.5f * kPi * std::pow(float(k) / float(kInnerRings), kInnerGrading);
        rings.push_back({centre - kBowlInner * std::cos(phi), kBowlInner * std::sin(phi), std::cos(phi),
                         -std::sin(phi)});
    }
    // (along, u, v) = (+Y, +Z, +X) is right-handed. The profile leaves the outer pole outward, so
    // the outer wall faces out and down, the rim up and the inner wall into the bowl.
    const procedural::RevolveFrame frame{glm::vec3(0.0f), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1), glm::vec3(1, 0, 0)};
    return procedural::revolve(frame, kRestGap, rings, centre - kBowlInner, kBowlSegments);
}

Scene ballBowl() {
    const std::vector<float> axis =
        procedural::gradedAxis(kBowlGroundHalfSize, kBowlGroundCells, kBowlGroundGrowth);
    const float ballCentre = kRestGap + (kBowlOuter - kBowlInner) + kRestGap + kBallRadius;
    std::vector<Mesh> meshes;
    meshes.push_back(Mesh{"ground", {coloured(procedural::gridPlane(axis, axis, 0.0f), kGroundColor)}});
    meshes.push_back(Mesh{"bowl", {coloured(makeBowl(), glm::vec4(0.9f, 0.88f, 0.82f, 1.0f))}});
    meshes.push_back(Mesh{"ball", {coloured(cubeSphere(glm::vec3(0.0f, ballCentre, 0.0f), kBallRadius,
                                                        kBallBandCells),
                                             glm::vec4(1.0f, 0.45f, 0.12f, 1.0f))}});
    return staticScene("ball-bowl", std::move(meshes));
}

// ---------------------------------------------------------------------------------------------
// hand: a palm-up hand, 1.98 long from the wrist to the middle fingertip. The palm is a rounded
// slab in the x-z plane (top at y = kPalmTop, front edge at x = 0); the four fingers are capsules
// pointing along +X whose base caps sit in the palm's front edge. Each finger bends at three
// joints, all about +Z, towards the palm side (+Y): MCP (the centre of its base cap: a ball
// joint), PIP and DIP. The PIP and DIP pivots lie kPivotOffset * radius towards the pad side of
// the finger's axis: then at the peak no vertex that follows one phalanx rigidly enters another
// (with pivots half as far out, the pad sides at the PIP bends overlap by up to 0.2 radii). The blended
// ring at each joint still thins to cos(bend / 2) of the finger's thickness, as linear blend
// skinning does. Skin: joint 0 is the wrist (the palm, rigidly), then MCP, PIP, DIP of each
// finger. Animation "curl": each finger curls from straight (t = 0) to its peak pose, holds it,
// and opens again (t = 3 s); finger f reaches its peak at 1.1 + 0.1 f s and holds it for 0.5 s,
// so all four are at their peaks over [1.4, 1.6]. At the peak the lowest point of each
// fingertip's cap is kContactGap above the palm's top (the DIP curl, 55 to 64 degrees, is solved
// for that; on the subdivided surface the gap is 0.007) and the rest of the finger is higher.

constexpr float kPalmRadius = 0.12f;      // half the thickness: the radius of the rounded rim
constexpr float kPalmHalfLength = 0.40f;  // of the flat top, along x
constexpr float kPalmHalfWidth = 0.38f;   // of the flat top, along z
constexpr float kPalmCentreX = -(kPalmHalfLength + kPalmRadius);
constexpr float kPalmTop = kPalmRadius;
constexpr int kPalmCells = 8;             // across the flat top, along x and along z
constexpr int kBandCells = 2;             // per quarter turn of the rounded rims (palm and fingers)
constexpr float kPivotOffset = 0.8f;      // PIP and DIP pivots, in finger radii towards the pad
constexpr float kBlendHalfWidth = 0.55f;  // of the skin blend around PIP and DIP, in finger radii
constexpr float kMaxRingSpacing = 0.07f;  // along a finger, outside the blend zones
constexpr float kContactGap = 0.004f;
constexpr float kCurlEnd = 3.0f;

struct Finger {
    const char* name;
    float knuckleX, z, radius;       // MCP position (y = 0) and the finger's radius
    float proximal, middle, distal;  // MCP to PIP, PIP to DIP, DIP to the centre of the tip's cap
    float mcpCurl, pipCurl;          // degrees at the peak; the DIP's curl is solved (distalCurl)
};
constexpr Finger kFingers[] = {
    {"index", -0.07f, 0.33f, 0.085f, 0.40f, 0.24f, 0.18f, 80.0f, 110.0f},
    {"middle", -0.05f, 0.11f, 0.088f, 0.44f, 0.27f, 0.19f, 80.0f, 115.0f},
    {"ring", -0.07f, -0.11f, 0.084f, 0.41f, 0.25f, 0.18f, 80.0f, 112.0f},
    {"little", -0.11f, -0.33f, 0.075f, 0.32f, 0.19f, 0.16f, 85.0f, 100.0f},
};
constexpr int kFingerCount = int(sizeof kFingers / sizeof kFingers[0]);

// (x, y) turned by `angle` radians about +Z.
glm::vec2 turn(glm::vec2 p, float angle) {
    return {p.x * std::cos(angle) - p.y * std::sin(angle), p.x * std::sin(angle) + p.y * std::cos(angle)};
}

// The DIP curl (radians) that puts the lowest point of the fingertip's cap at kPalmTop +
// kContactGap in the peak pose. In the finger's x-y plane, relative to the MCP: the PIP pivot is
// at turn((proximal, offset), a1), the DIP pivot a further turn((middle, 0), a1 + a2), and the
// tip's centre a further turn((distal, -offset), a1 + a2 + a3). The tip's centre must be at
// height h = kPalmTop + kContactGap + radius, so with (distal, -offset) = rho (cos psi, sin psi):
// rho sin(a1 + a2 + a3 + psi) = h - dip.y, taking the root past the horizontal (tip pointing down).
float distalCurl(const Finger& f) {
    const float a1 = radians(f.mcpCurl), a2 = radians(f.pipCurl), offset = kPivotOffset * f.radius;
    const glm::vec2 dip = turn({f.proximal, offset}, a1) + turn({f.middle, 0.0f}, a1 + a2);
    const float rho = std::hypot(f.distal, offset), psi = std::atan2(-offset, f.distal);
    const float s = (kPalmTop + kContactGap + f.radius - dip.y) / rho;
    return kPi - std::asin(std::clamp(s, -1.0f, 1.0f)) - psi - a1 - a2;
}

Primitive makePalm() {
    std::vector<float> xs, zs;
    for (int k = 0; k <= kPalmCells; ++k) {
        xs.push_back(kPalmHalfLength * (2.0f * float(k) / kPalmCells - 1.0f));
        zs.push_back(kPalmHalfWidth * (2.0f * float(k) / kPalmCells - 1.0f));
    }
    Primitive p = procedural::roundedBox(glm::vec3(kPalmCentreX, 0.0f, 0.0f), kPalmRadius,
                                         procedural::roundedAxis(xs, kBandCells),
                                         procedural::roundedAxis({0.0f}, kBandCells),
                                         procedural::roundedAxis(zs, kBandCells));
    p.joints.assign(p.positions.size(), glm::uvec4(0));
    p.weights.assign(p.positions.size(), glm::vec4(1, 0, 0, 0));
    return p;
}

// Finger f's capsule, skinned to skin joints mcp, mcp + 1 (PIP), mcp + 2 (DIP). Rings are placed
// at both ends and the middle of each blend zone, and elsewhere at most kMaxRingSpacing apart.
Primitive makeFinger(const Finger& f, uint32_t mcp) {
    const float pip = f.proximal, dip = f.proximal + f.middle, length = dip + f.distal;
    const float w = kBlendHalfWidth * f.radius;
    const float knots[] = {0.0f, pip - w, pip, pip + w, dip - w, dip, dip + w, length};
    std::vector<float> xs = {0.0f};
    for (size_t k = 1; k < sizeof knots / sizeof knots[0]; ++k) {
        const float a = knots[k - 1], b = knots[k];
        const int cells = std::max(1, int(std::ceil((b - a) / kMaxRingSpacing)));
        for (int c = 1; c < cells; ++c) xs.push_back(a + (b - a) * float(c) / float(cells));
        xs.push_back(b);
    }
    const std::vector<procedural::AxisSample> round = procedural::roundedAxis({0.0f}, kBandCells);
    Primitive p = procedural::roundedBox(glm::vec3(f.knuckleX, 0.0f, f.z), f.radius,
                                         procedural::roundedAxis(xs, kBandCells), round, round);
    // Weights from the distance along the finger: rigid outside the blend zones, linear inside
    // them (snapped to 0 and 1 at the zone ends, which float rounding may miss by an ulp).
    for (const glm::vec3& q : p.positions) {
        const float s = q.x - f.knuckleX;
        const uint32_t lower = s < dip - w ? mcp : mcp + 1;
        float u = std::clamp((s - ((s < dip - w ? pip : dip) - w)) / (2.0f * w), 0.0f, 1.0f);
        if (u < 1e-3f) u = 0.0f;
        if (u > 1.0f - 1e-3f) u = 1.0f;
        if (u == 0.0f || u == 1.0f) {
            p.joints.emplace_back(u == 0.0f ? lower : lower + 1, 0, 0, 0);
            p.weights.emplace_back(1, 0, 0, 0);
        } else {
            p.joints.emplace_back(lower, lower + 1, 0, 0);
            p.weights.emplace_back(1.0f - u, u, 0, 0);
        }
    }
    return p;
}

Scene hand() {
    Scene scene;
    scene.name = "hand";
    enum : int { kRoot, kHand, kWrist, kFirstJoint };
    const glm::vec4 skinColor(0.92f, 0.72f, 0.6f, 1.0f);

    Mesh mesh{"hand", {coloured(makePalm(), skinColor)}};
    for (int f = 0; f < kFingerCount; ++f)
        mesh.primitives.push_back(coloured(makeFinger(kFingers[f], uint32_t(1 + 3 * f)), skinColor));
    scene.meshes.push_back(std::move(mesh));

    scene.nodes.resize(size_t(kFirstJoint + 3 * kFingerCount));
    scene.nodes[kRoot].name = "root";
    scene.nodes[kRoot].children = {kHand, kWrist};
    scene.nodes[kHand].name = "hand";
    scene.nodes[kHand].parent = kRoot;
    scene.nodes[kHand].mesh = 0;
    scene.nodes[kHand].skin = 0;
    Node& wrist = scene.nodes[kWrist];
    wrist.name = "wrist";
    wrist.parent = kRoot;
    wrist.translation = glm::vec3(2.0f * kPalmCentreX, 0.0f, 0.0f);  // the palm's back edge

    Skin skin;
    skin.name = "hand";
    skin.joints.push_back(kWrist);
    Animation curl;
    curl.name = "curl";
    curl.start = 0.0f;
    curl.end = kCurlEnd;
    const char* jointNames[3] = {"mcp", "pip", "dip"};
    for (int f = 0; f < kFingerCount; ++f) {
        const Finger& finger = kFingers[f];
        const float offset = kPivotOffset * finger.radius;
        const glm::vec3 local[3] = {glm::vec3(finger.knuckleX, 0.0f, finger.z) - wrist.translation,
                                    glm::vec3(finger.proximal, offset, 0.0f), glm::vec3(finger.middle, 0.0f, 0.0f)};
        const float peak[3] = {radians(finger.mcpCurl), radians(finger.pipCurl), distalCurl(finger)};
        const float times[4] = {0.0f, 1.1f + 0.1f * float(f), 1.6f + 0.1f * float(f), kCurlEnd};
        for (int j = 0; j < 3; ++j) {
            const int n = kFirstJoint + 3 * f + j;
            Node& node = scene.nodes[size_t(n)];
            node.name = std::string(finger.name) + "_" + jointNames[j];
            node.parent = j == 0 ? kWrist : n - 1;
            node.translation = local[j];
            if (j < 2) node.children = {n + 1};
            if (j == 0) wrist.children.push_back(n);
            skin.joints.push_back(n);

            AnimationSampler sampler;
            sampler.interpolation = Interpolation::Linear;
            for (int k = 0; k < 4; ++k) {
                const glm::quat q = glm::angleAxis(k == 1 || k == 2 ? peak[j] : 0.0f, glm::vec3(0, 0, 1));
                sampler.times.push_back(times[k]);
                sampler.values.emplace_back(q.x, q.y, q.z, q.w);
            }
            curl.channels.push_back(AnimationChannel{n, AnimationPath::Rotation, int(curl.samplers.size())});
            curl.samplers.push_back(std::move(sampler));
        }
    }
    // The bind pose is the rest pose: each inverse bind matrix undoes its joint's rest transform.
    scene.roots = {kRoot};
    const std::vector<glm::mat4> rest = poseNodes(scene, -1, 0.0f);
    for (int joint : skin.joints) skin.inverseBindMatrices.push_back(glm::inverse(rest[size_t(joint)]));
    scene.skins.push_back(std::move(skin));
    scene.animations.push_back(std::move(curl));
    return scene;
}

// ---------------------------------------------------------------------------------------------
// bleeding: the scene of the indirect light (issue 11). A red floor (x from kWallX to 3, z from -2
// to 2) meets a green wall (x = kWallX, facing +x, 2 high) along one edge; a white ball of radius
// kWhiteBallRadius floats kWhiteBallGap over the floor and kWhiteBallGap from the wall, so that both colours bleed
// onto it and nothing touches.

constexpr float kWallX = -1.0f;
constexpr float kWhiteBallRadius = 0.5f;
constexpr float kWhiteBallGap = 0.05f;

std::vector<float> uniformAxis(float from, float to, int cells) {
    std::vector<float> out;
    for (int i = 0; i <= cells; ++i) out.push_back(from + (to - from) * float(i) / float(cells));
    return out;
}

Scene bleeding() {
    std::vector<Mesh> meshes;
    meshes.push_back(Mesh{"ground", {coloured(procedural::gridPlane(uniformAxis(kWallX, 3.0f, 16), uniformAxis(-2.0f, 2.0f, 16), 0.0f),
                                              glm::vec4(0.80f, 0.12f, 0.10f, 1.0f))}});
    // The wall: a grid in y = 0 over x in [-2, 0], turned by -90 degrees about z (x, y, z) ->
    // (y, -x, z), a rotation, so it keeps its winding and faces +x, then moved to x = kWallX.
    Primitive wall = procedural::gridPlane(uniformAxis(-2.0f, 0.0f, 8), uniformAxis(-2.0f, 2.0f, 16), 0.0f);
    for (glm::vec3& q : wall.positions) q = glm::vec3(q.y + kWallX, -q.x, q.z);
    for (glm::vec3& n : wall.normals) n = glm::vec3(1.0f, 0.0f, 0.0f);
    meshes.push_back(Mesh{"wall", {coloured(std::move(wall), glm::vec4(0.12f, 0.70f, 0.15f, 1.0f))}});
    const glm::vec3 centre(kWallX + kWhiteBallGap + kWhiteBallRadius, kWhiteBallGap + kWhiteBallRadius, 0.0f);
    meshes.push_back(Mesh{"ball", {coloured(cubeSphere(centre, kWhiteBallRadius, kSphereBandCells), glm::vec4(0.9f, 0.9f, 0.9f, 1.0f))}});
    return staticScene("bleeding", std::move(meshes));
}

}  // namespace

std::vector<std::string> builtinSceneNames() {
    return {"tube", "sphere-plane", "merged-sphere-plane", "open-tube", "ball-bowl", "hand", "bleeding"};
}

Scene builtinScene(const std::string& name) {
    if (name == "tube") return builtinScene();
    if (name == "sphere-plane") return spherePlane();
    if (name == "merged-sphere-plane") return mergedSpherePlane();
    if (name == "open-tube") return openTube();
    if (name == "ball-bowl") return ballBowl();
    if (name == "hand") return hand();
    if (name == "bleeding") return bleeding();
    std::string names;
    for (const std::string& n : builtinSceneNames()) names += (names.empty() ? "" : ", ") + n;
    throw InputError("unknown built-in scene '" + name + "'; the built-in scenes are: " + names);
}

void addGroundPlane(Scene& scene, glm::vec3 lo, glm::vec3 hi) {
    constexpr int kCells = 48;
    const glm::vec3 extent = hi - lo;
    if (!std::isfinite(extent.x) || !std::isfinite(extent.y) || !std::isfinite(extent.z) || extent.x < 0.0f ||
        extent.y < 0.0f || extent.z < 0.0f)
        throw InputError("addGroundPlane: the bounds are empty or not finite");
    // size: the largest side of the bounds (1 for a single point). An x or z side shorter than a
    // quarter of it is widened to that, so that a thin upright scene still gets a usable floor.
    float size = std::max({extent.x, extent.y, extent.z});
    if (size == 0.0f) size = 1.0f;
    const glm::vec3 middle = 0.5f * (lo + hi);
    const float halfX = 0.75f * std::max(extent.x, 0.25f * size), halfZ = 0.75f * std::max(extent.z, 0.25f * size);
    std::vector<float> xs, zs;
    for (int i = 0; i <= kCells; ++i) {
        const float u = 2.0f * float(i) / float(kCells) - 1.0f;
        xs.push_back(middle.x + halfX * u);
        zs.push_back(middle.z + halfZ * u);
    }
    // Tiny bounds far from the origin would round neighbouring grid lines onto each other.
    for (int i = 1; i <= kCells; ++i)
        if (!(xs[size_t(i)] > xs[size_t(i) - 1] && zs[size_t(i)] > zs[size_t(i) - 1]))
            throw InputError("addGroundPlane: the bounds are too small for their distance from the origin");
    scene.meshes.push_back(
        Mesh{"ground", {coloured(procedural::gridPlane(xs, zs, lo.y - 0.001f * size), kGroundColor)}});
    Node node;
    node.name = "ground";
    node.mesh = int(scene.meshes.size()) - 1;
    scene.nodes.push_back(node);
    scene.roots.push_back(int(scene.nodes.size()) - 1);
}

}  // namespace dao
