// The base model of tests/test_broken_variants.cpp: a small, real skinned glTF (a capped cylinder
// on a chain of three joints, bent by one animation), as editable data (Arm) and as a glTF
// document plus its binary buffer (Gltf), which serialise() makes from an Arm.
#pragma once

#include <cstring>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "gltf_builder.h"

namespace dao::test::arm {

using Json = nlohmann::json;

constexpr int kRings = 5, kSegments = 12;
constexpr float kLength = 1.5f, kRadius = 0.25f, kJointSpacing = 0.75f;

// Accessor i lives in buffer view i; serialise() writes them in this order.
enum Accessor { kPosition, kJoints, kWeights, kIndices, kInverseBind, kKeyTimes, kKeyRotations };

// Nodes: 0 the mesh (skin 0), 1-2-3 the joint chain root -> elbow -> wrist. The scene lists 0, 1.
constexpr int kArmNode = 0, kRootJoint = 1, kElbowJoint = 2, kWristJoint = 3;

// The binary data of the model. Variants edit it before serialise(), or edit the document after.
struct Arm {
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;  // triangles, counter-clockwise seen from outside
    int indexType = 5123;           // UNSIGNED_SHORT; 5121, 5125 or 5126 (FLOAT) also serialise
    std::vector<glm::u16vec4> joints;
    bool shortJoints = false;  // JOINTS_0 as UNSIGNED_SHORT instead of UNSIGNED_BYTE
    std::vector<glm::vec4> weights;
    std::vector<glm::mat4> inverseBind;
    std::vector<float> keyTimes;
    std::vector<glm::vec4> keyRotations;  // quaternions x, y, z, w
};

// A capped cylinder along +Y: kRings rings of kSegments vertices and two cap centres (62
// vertices, 120 triangles), each ring weighted linearly between the two nearest joints; the
// animation swings the elbow about Z and back over one second.
inline Arm baseArm() {
    Arm a;
    for (int r = 0; r < kRings; ++r) {
        const float y = kLength * float(r) / float(kRings - 1), h = y / kJointSpacing;
        const int j = std::min(int(h), 1);
        for (int s = 0; s < kSegments; ++s) {
            const float angle = 2.0f * float(M_PI) * float(s) / float(kSegments);
            a.positions.emplace_back(kRadius * std::cos(angle), y, kRadius * std::sin(angle));
            a.joints.emplace_back(j, j + 1, 0, 0);
            a.weights.emplace_back(float(j + 1) - h, h - float(j), 0, 0);
        }
    }
    const uint32_t bottom = uint32_t(a.positions.size()), top = bottom + 1;
    a.positions.emplace_back(0, 0, 0);
    a.positions.emplace_back(0, kLength, 0);
    a.joints.emplace_back(0, 0, 0, 0);
    a.joints.emplace_back(2, 0, 0, 0);
    a.weights.emplace_back(1, 0, 0, 0);
    a.weights.emplace_back(1, 0, 0, 0);
    const auto at = [](int r, int s) { return uint32_t(r * kSegments + (s % kSegments)); };
    for (int s = 0; s < kSegments; ++s) {
        for (int r = 0; r + 1 < kRings; ++r)
            a.indices.insert(a.indices.end(),
                             {at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s), at(r + 1, s + 1), at(r, s + 1)});
        a.indices.insert(a.indices.end(),
                         {bottom, at(0, s), at(0, s + 1), top, at(kRings - 1, s + 1), at(kRings - 1, s)});
    }
    for (int j = 0; j < 3; ++j)
        a.inverseBind.push_back(glm::translate(glm::mat4(1.0f), glm::vec3(0, -kJointSpacing * float(j), 0)));
    const float half = 0.5f * glm::radians(50.0f);
    a.keyTimes = {0.0f, 0.5f, 1.0f};
    a.keyRotations = {{0, 0, 0, 1}, {0, 0, std::sin(half), std::cos(half)}, {0, 0, 0, 1}};
    return a;
}

// A glTF document as JSON plus the bytes of its buffer 0 (the GLB's BIN chunk).
struct Gltf {
    Json doc;
    std::vector<uint8_t> bin;

    Json& accessor(int i) { return doc["accessors"][size_t(i)]; }
    Json& view(int i) { return doc["bufferViews"][size_t(i)]; }
    Json& node(int i) { return doc["nodes"][size_t(i)]; }
    Json& primitive() { return doc["meshes"][0]["primitives"][0]; }
    Json& skin() { return doc["skins"][0]; }
    Json& animation() { return doc["animations"][0]; }
    // Appends nodes (given as JSON objects), returning the index of the first.
    int addNodes(const std::vector<Json>& nodes) {
        const int first = int(doc["nodes"].size());
        for (const Json& n : nodes) doc["nodes"].push_back(n);
        return first;
    }
    std::vector<char> glb() const { return dao::test::makeGlb(doc.dump(), bin); }
};

template <typename T>
inline std::vector<T> flatten(const std::vector<glm::vec<4, T>>& v) {
    std::vector<T> out;
    for (const auto& e : v) out.insert(out.end(), {e.x, e.y, e.z, e.w});
    return out;
}

inline Gltf serialise(const Arm& a) {
    Gltf g;
    Json views = Json::array(), accessors = Json::array();
    const auto add = [&](size_t offset, const char* type, int componentType, size_t count) {
        views.push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", g.bin.size() - offset}});
        accessors.push_back(
            {{"bufferView", views.size() - 1}, {"componentType", componentType}, {"count", count}, {"type", type}});
    };
    std::vector<float> positions;
    for (const glm::vec3& p : a.positions) positions.insert(positions.end(), {p.x, p.y, p.z});
    add(dao::test::appendValues<float>(g.bin, positions), "VEC3", 5126, a.positions.size());

    std::vector<uint16_t> joints = flatten(a.joints);
    size_t offset = a.shortJoints
                        ? dao::test::appendValues<uint16_t>(g.bin, joints)
                        : dao::test::appendValues<uint8_t>(g.bin, std::vector<uint8_t>(joints.begin(), joints.end()));
    add(offset, "VEC4", a.shortJoints ? 5123 : 5121, a.joints.size());
    add(dao::test::appendValues<float>(g.bin, flatten(a.weights)), "VEC4", 5126, a.weights.size());

    const std::vector<uint32_t>& i = a.indices;
    switch (a.indexType) {
        case 5121:
            offset = dao::test::appendValues<uint8_t>(g.bin, std::vector<uint8_t>(i.begin(), i.end()));
            break;
        case 5125:
            offset = dao::test::appendValues<uint32_t>(g.bin, i);
            break;
        case 5126:
            offset = dao::test::appendValues<float>(g.bin, std::vector<float>(i.begin(), i.end()));
            break;
        default:
            offset = dao::test::appendValues<uint16_t>(g.bin, std::vector<uint16_t>(i.begin(), i.end()));
    }
    add(offset, "SCALAR", a.indexType, a.indices.size());

    std::vector<float> matrices;
    for (const glm::mat4& m : a.inverseBind)
        for (int c = 0; c < 4; ++c) matrices.insert(matrices.end(), {m[c].x, m[c].y, m[c].z, m[c].w});
    add(dao::test::appendValues<float>(g.bin, matrices), "MAT4", 5126, a.inverseBind.size());
    add(dao::test::appendValues<float>(g.bin, a.keyTimes), "SCALAR", 5126, a.keyTimes.size());
    add(dao::test::appendValues<float>(g.bin, flatten(a.keyRotations)), "VEC4", 5126, a.keyRotations.size());

    g.doc = {{"asset", {{"version", "2.0"}, {"generator", "dao test_broken_variants"}}},
             {"buffers", {{{"byteLength", g.bin.size()}}}},
             {"bufferViews", views},
             {"accessors", accessors},
             {"meshes",
              {{{"name", "arm"},
                {"primitives",
                 {{{"attributes", {{"POSITION", kPosition}, {"JOINTS_0", kJoints}, {"WEIGHTS_0", kWeights}}},
                   {"indices", kIndices}}}}}}},
             {"skins", {{{"joints", {kRootJoint, kElbowJoint, kWristJoint}}, {"inverseBindMatrices", kInverseBind}}}},
             {"nodes",
              {{{"name", "arm"}, {"mesh", 0}, {"skin", 0}},
               {{"name", "root"}, {"children", {kElbowJoint}}},
               {{"name", "elbow"}, {"translation", {0, kJointSpacing, 0}}, {"children", {kWristJoint}}},
               {{"name", "wrist"}, {"translation", {0, kJointSpacing, 0}}}}},
             {"scenes", {{{"nodes", {kArmNode, kRootJoint}}}}},
             {"scene", 0},
             {"animations",
              {{{"name", "wave"},
                {"samplers", {{{"input", kKeyTimes}, {"output", kKeyRotations}, {"interpolation", "LINEAR"}}}},
                {"channels", {{{"sampler", 0}, {"target", {{"node", kElbowJoint}, {"path", "rotation"}}}}}}}}}};
    return g;
}

inline std::vector<char> baseGlb() {
    return serialise(baseArm()).glb();
}

// Byte offsets of the GLB's chunks: JSON data at [20, jsonEnd), BIN data at [jsonEnd + 8, size).
inline size_t jsonEnd(const std::vector<char>& glb) {
    uint32_t length;
    std::memcpy(&length, glb.data() + 12, 4);
    return 20 + length;
}

}  // namespace dao::test::arm
