// dao: glTF 2.0 import (dao::loadGltf).
//
// tinygltf parses the file (JSON, GLB container, base64 and external buffers); everything after
// that is checked here before it is used: every index into another array, every byte range (see
// gltf_accessors.cpp), the node graph (one parent per node, no cycles), value types and finiteness.
// Any problem becomes one InputError "<file>: <what>".
//
// Decisions beyond the glTF specification (the repairs are also listed in scene.h):
// - A "weights" channel on a node without morph targets is ignored.
// - Every set of JOINTS_n/WEIGHTS_n is kept; a vertex's weights over all sets are scaled to sum 1
//   only when they do not already. Morph targets: POSITION only (dao computes the normals).
// - A weight slightly below zero (> -1e-4, rounding in exporters) is clamped to 0; a more negative
//   one is an error. A joint index whose weight is 0 is set to 0, so garbage in unused slots
//   (which exporters do write) neither fails the joint range check nor reaches the GPU.
// - A primitive drawn by a skinned node but lacking JOINTS_0/WEIGHTS_0 is bound rigidly to the
//   skin's first joint (joints 0, weights (1,0,0,0)), the same rule as for all-zero weights.
// - Given normals are renormalised; a zero one is replaced by the computed (area-weighted) normal.
// - Primitives left without a single triangle (all degenerate) are dropped like point primitives.
// - Channels targeting a node that gives "matrix" are kept, but poseNodes does not apply them
//   (the specification forbids animating such nodes).
// - Materials: only the base colour is used (gltf_materials.cpp). A texture whose primitive lacks
//   its TEXCOORD set, or whose only image is in an extension (basisu, webp), is not drawn; the
//   factor and COLOR_0 still are. An image that is used but does not decode is an error.
// - A sampler's key times must be finite and non-decreasing (the specification says increasing;
//   equal neighbours are accepted and sampled as a jump).
#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "dao/error.h"
#include "dao/scene.h"
#include "gltf_accessors.h"
#include "gltf_materials.h"

namespace dao {
namespace {

using gltf::AccessorRule;
using gltf::fail;

constexpr unsigned kUnsignedIndex = gltf::kUnsignedByte | gltf::kUnsignedShort | gltf::kUnsignedInt;
constexpr unsigned kAnyInt16 = gltf::kByte | gltf::kUnsignedByte | gltf::kShort | gltf::kUnsignedShort;

const AccessorRule kPositionRule{"POSITION", TINYGLTF_TYPE_VEC3, gltf::kFloat};
// KHR_mesh_quantization admits integer positions, normalized or not, and normalized signed normals.
const AccessorRule kQuantizedPositionRule{"POSITION", TINYGLTF_TYPE_VEC3, gltf::kFloat | kAnyInt16, false};
const AccessorRule kNormalRule{"NORMAL", TINYGLTF_TYPE_VEC3, gltf::kFloat};
const AccessorRule kQuantizedNormalRule{"NORMAL", TINYGLTF_TYPE_VEC3,
                                        gltf::kFloat | gltf::kByte | gltf::kShort};
const AccessorRule kJointsRule{"JOINTS_0", TINYGLTF_TYPE_VEC4, gltf::kUnsignedByte | gltf::kUnsignedShort};
const AccessorRule kWeightsRule{"WEIGHTS_0", TINYGLTF_TYPE_VEC4,
                                gltf::kFloat | gltf::kUnsignedByte | gltf::kUnsignedShort};
const AccessorRule kIndicesRule{"indices", TINYGLTF_TYPE_SCALAR, kUnsignedIndex};
const AccessorRule kTimesRule{"animation input", TINYGLTF_TYPE_SCALAR, gltf::kFloat};
const AccessorRule kVec3OutputRule{"animation output", TINYGLTF_TYPE_VEC3, gltf::kFloat};
// Rotation outputs may also be normalized integers (glTF 2.0, "Animations").
const AccessorRule kRotationOutputRule{"animation output", TINYGLTF_TYPE_VEC4, gltf::kFloat | kAnyInt16};
const AccessorRule kInverseBindRule{"inverseBindMatrices", TINYGLTF_TYPE_MAT4, gltf::kFloat};
const AccessorRule kMorphPositionRule{"morph target POSITION", TINYGLTF_TYPE_VEC3, gltf::kFloat};
const AccessorRule kQuantizedMorphPositionRule{"morph target POSITION", TINYGLTF_TYPE_VEC3, gltf::kFloat | kAnyInt16, false};
const AccessorRule kWeightsOutputRule{"animation output", TINYGLTF_TYPE_SCALAR, gltf::kFloat | kAnyInt16};

// Morph targets: at most this many per mesh, and this many displacements over the whole model
// (targets times vertices), so that a file cannot make dao allocate without bound.
constexpr size_t kMaxMorphTargets = 256;
constexpr size_t kMaxMorphElements = size_t(1) << 26;
// Sets of four joints and weights per vertex (JOINTS_n/WEIGHTS_n): 64 influences.
constexpr int kMaxInfluenceSets = 16;
constexpr size_t kMaxInfluenceElements = size_t(1) << 26;

std::string str(size_t v) { return std::to_string(v); }

// Every value finite once narrowed to float (1e300 is a finite double but an infinite float).
bool finite(const std::vector<double>& v) {
    return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(float(x)); });
}

class Importer {
public:
    Importer(const tinygltf::Model& model, const std::string& file) : m_(model), file_(file) {}

    Scene run() {
        checkExtensions();
        importNodes();
        importSkins();
        gltf::importMaterials(m_, file_, s_);
        importMeshes();
        importAnimations();
        chooseRoots();
        size_t faces = 0;
        const std::vector<Instance> instances = sceneInstances(s_);
        for (const Instance& inst : instances)
            for (const Primitive& p : s_.meshes[size_t(inst.mesh)].primitives)
                faces += p.faceVertexCounts.size();
        if (faces == 0) error("the scene contains no triangles" + whyNoTriangles(instances));
        return std::move(s_);
    }

private:
    [[noreturn]] void error(const std::string& what) const { fail(file_, what); }

    // ": <why>" for a scene without triangles: no mesh drawn, or why each drawn mesh has none.
    std::string whyNoTriangles(const std::vector<Instance>& instances) const {
        if (instances.empty()) return ": none of its nodes has a mesh";
        std::vector<std::string> why;
        std::vector<bool> seen(s_.meshes.size(), false);
        for (const Instance& inst : instances) {
            const size_t mesh = size_t(inst.mesh);
            if (seen[mesh]) continue;
            seen[mesh] = true;
            if (m_.meshes[mesh].primitives.empty()) why.push_back("mesh " + str(mesh) + " has no primitives");
            why.insert(why.end(), skipped_[mesh].begin(), skipped_[mesh].end());
        }
        return ": " + why.front() + (why.size() > 1 ? " (and " + str(why.size() - 1) + " more like it)" : "");
    }

    void checkRange(int index, size_t size, const std::string& who, const char* what) const {
        if (index < 0 || size_t(index) >= size)
            error(who + " refers to " + what + " " + std::to_string(index) + ", but there are " + str(size));
    }

    void checkExtensions() {
        for (const std::string& ext : m_.extensionsRequired) {
            // Appearance-only extensions can be ignored; anything else that changes geometry cannot.
            const bool ignorable = ext.rfind("KHR_materials_", 0) == 0 || ext == "KHR_texture_transform" ||
                                   ext == "KHR_texture_basisu" || ext == "EXT_texture_webp" ||
                                   ext == "KHR_mesh_quantization" || ext == "KHR_techniques_webgl" ||
                                   ext == "KHR_technique_webgl" ||
                                   // decoded by the parser (gltf_compression.h)
                                   ext == "EXT_meshopt_compression" || ext == "KHR_draco_mesh_compression";
            if (!ignorable) error("requires the extension " + ext + ", which dao does not support");
        }
        quantized_ = std::find(m_.extensionsUsed.begin(), m_.extensionsUsed.end(), "KHR_mesh_quantization") !=
                     m_.extensionsUsed.end();
    }

    void importNodes() {
        const size_t n = m_.nodes.size();
        s_.nodes.resize(n);
        for (size_t i = 0; i < n; ++i) {
            const tinygltf::Node& src = m_.nodes[i];
            Node& dst = s_.nodes[i];
            const std::string who = "node " + str(i);
            dst.name = src.name;
            if (src.mesh != -1) checkRange(src.mesh, m_.meshes.size(), who, "mesh");
            if (src.skin != -1) checkRange(src.skin, m_.skins.size(), who, "skin");
            dst.mesh = src.mesh;
            dst.skin = src.skin;
            if (!src.matrix.empty()) {
                if (src.matrix.size() != 16 || !finite(src.matrix)) error(who + " has an invalid matrix");
                dst.hasMatrix = true;
                for (int k = 0; k < 16; ++k)
                    dst.matrix[k / 4][k % 4] = float(src.matrix[size_t(k)]);  // column-major
            }
            if ((!src.translation.empty() && src.translation.size() != 3) || !finite(src.translation) ||
                (!src.rotation.empty() && src.rotation.size() != 4) || !finite(src.rotation) ||
                (!src.scale.empty() && src.scale.size() != 3) || !finite(src.scale))
                error(who + " has an invalid translation, rotation or scale");
            if (!src.translation.empty())
                dst.translation = glm::vec3(src.translation[0], src.translation[1], src.translation[2]);
            if (!src.scale.empty()) dst.scale = glm::vec3(src.scale[0], src.scale[1], src.scale[2]);
            if (!src.rotation.empty()) {
                const glm::quat q(float(src.rotation[3]), float(src.rotation[0]), float(src.rotation[1]),
                                  float(src.rotation[2]));
                const float len = glm::length(q);
                if (!(len > 1e-6f) || !std::isfinite(len))
                    error(who + " has a zero or huge rotation quaternion");
                dst.rotation = q / len;
            }
            if (!src.weights.empty()) {
                if (!finite(src.weights)) error(who + " has non-finite morph weights");
                dst.weights.assign(src.weights.begin(), src.weights.end());
            }
            for (int c : src.children) {
                checkRange(c, n, who, "child node");
                if (size_t(c) == i) error(who + " is its own child");
                if (s_.nodes[size_t(c)].parent != -1)
                    error("node " + std::to_string(c) + " has two parents (nodes " +
                          std::to_string(s_.nodes[size_t(c)].parent) + " and " + str(i) + ")");
                s_.nodes[size_t(c)].parent = int(i);
                dst.children.push_back(c);
            }
        }
        // With at most one parent per node, a cycle is a parent chain that comes back onto itself.
        // state: 0 unseen, 1 on the chain being walked, 2 known to reach a root.
        std::vector<uint8_t> state(n, 0);
        std::vector<int> chain;
        for (size_t i = 0; i < n; ++i) {
            chain.clear();
            int cur = int(i);
            while (cur != -1 && state[size_t(cur)] == 0) {
                state[size_t(cur)] = 1;
                chain.push_back(cur);
                cur = s_.nodes[size_t(cur)].parent;
            }
            if (cur != -1 && state[size_t(cur)] == 1)
                error("node " + std::to_string(cur) + " is part of a cycle");
            for (int c : chain) state[size_t(c)] = 2;
        }
    }

    void importSkins() {
        for (size_t k = 0; k < m_.skins.size(); ++k) {
            const tinygltf::Skin& src = m_.skins[k];
            const std::string who = "skin " + str(k);
            Skin dst;
            dst.name = src.name;
            if (src.joints.empty()) error(who + " has no joints");
            for (int j : src.joints) checkRange(j, m_.nodes.size(), who, "joint node");
            if (src.skeleton != -1) checkRange(src.skeleton, m_.nodes.size(), who, "skeleton node");
            dst.joints = src.joints;
            const size_t count = dst.joints.size();
            if (src.inverseBindMatrices == -1) {
                dst.inverseBindMatrices.assign(count, glm::mat4(1.0f));
            } else {
                if (gltf::accessorCount(m_, src.inverseBindMatrices, kInverseBindRule, who, file_) < count)
                    error(who + " has fewer inverse bind matrices than its " + str(count) + " joints");
                const std::vector<float> f =
                    gltf::readFloats(m_, src.inverseBindMatrices, kInverseBindRule, who, file_);
                dst.inverseBindMatrices.resize(count);
                for (size_t j = 0; j < count; ++j)
                    for (int e = 0; e < 16; ++e)
                        dst.inverseBindMatrices[j][e / 4][e % 4] = f[j * 16 + size_t(e)];
            }
            s_.skins.push_back(std::move(dst));
        }
    }

    void importMeshes() {
        // Joint indices are checked against every skin a mesh is drawn with.
        std::vector<int> smallestSkin(m_.meshes.size(), std::numeric_limits<int>::max());
        for (const Node& node : s_.nodes)
            if (node.mesh >= 0 && node.skin >= 0)
                smallestSkin[size_t(node.mesh)] =
                    std::min(smallestSkin[size_t(node.mesh)], int(s_.skins[size_t(node.skin)].joints.size()));
        for (size_t mi = 0; mi < m_.meshes.size(); ++mi) {
            Mesh mesh;
            mesh.name = m_.meshes[mi].name;
            const bool skinned = smallestSkin[mi] != std::numeric_limits<int>::max();
            skipped_.emplace_back();
            for (size_t pi = 0; pi < m_.meshes[mi].primitives.size(); ++pi) {
                Primitive p;
                const std::string who = "mesh " + str(mi) + " primitive " + str(pi);
                std::string skipped;
                if (!importPrimitive(m_.meshes[mi].primitives[pi], who, skinned, p, skipped)) {
                    skipped_.back().push_back(who + " " + skipped);
                } else {
                    std::vector<const std::vector<glm::uvec4>*> sets{&p.joints};
                    for (const auto& more : p.moreJoints) sets.push_back(&more);
                    for (const auto* set : sets)
                        for (const glm::uvec4& j : *set)
                            for (int c = 0; c < 4; ++c)
                                if (j[c] >= uint32_t(smallestSkin[mi]))
                                    error(who + " uses joint " + std::to_string(j[c]) +
                                          ", but it is drawn with a skin of " + std::to_string(smallestSkin[mi]) +
                                          " joints");
                    mesh.primitives.push_back(std::move(p));
                }
            }
            importMorphWeights(m_.meshes[mi], "mesh " + str(mi), mesh);
            s_.meshes.push_back(std::move(mesh));
        }
        for (size_t i = 0; i < s_.nodes.size(); ++i) {
            const Node& node = s_.nodes[i];
            if (node.weights.empty() || node.mesh < 0) continue;
            const size_t targets = s_.meshes[size_t(node.mesh)].weights.size();
            if (node.weights.size() != targets)
                error("node " + str(i) + " has " + str(node.weights.size()) + " morph weights, but its mesh has " +
                      str(targets) + " morph targets");
        }
    }

    // The mesh's default weights, one per morph target; every primitive must have that many targets.
    void importMorphWeights(const tinygltf::Mesh& src, const std::string& who, Mesh& mesh) {
        size_t targets = 0;
        for (const tinygltf::Primitive& p : src.primitives) targets = std::max(targets, p.targets.size());
        if (targets > kMaxMorphTargets)
            error(who + " has " + str(targets) + " morph targets; dao reads at most " + str(kMaxMorphTargets));
        for (const Primitive& p : mesh.primitives)
            if (p.morphTargets.size() != targets)
                error(who + ": its primitives have different numbers of morph targets");
        if (!src.weights.empty() && src.weights.size() != targets)
            error(who + " has " + str(src.weights.size()) + " weights for " + str(targets) + " morph targets");
        if (!finite(src.weights)) error(who + " has non-finite morph weights");
        mesh.weights.assign(targets, 0.0f);
        for (size_t t = 0; t < src.weights.size(); ++t) mesh.weights[t] = float(src.weights[t]);
    }

    // Fills `out`; returns false when the primitive has no triangles to draw, saying why in `skipped`.
    bool importPrimitive(const tinygltf::Primitive& src, const std::string& who, bool skinned, Primitive& out,
                         std::string& skipped) {
        const auto attribute = [&](const char* name) {
            const auto it = src.attributes.find(name);
            return it == src.attributes.end() ? -1 : it->second;
        };
        const int position = attribute("POSITION");
        if (position < 0) error(who + " has no POSITION");
        if (src.mode < TINYGLTF_MODE_POINTS || src.mode > TINYGLTF_MODE_TRIANGLE_FAN)
            error(who + " has unknown mode " + std::to_string(src.mode));
        if (src.mode < TINYGLTF_MODE_TRIANGLES) {
            skipped = std::string("draws ") + (src.mode == TINYGLTF_MODE_POINTS ? "points" : "lines") + " (mode " +
                      std::to_string(src.mode) + "), which dao skips";
            return false;
        }

        const std::vector<float> pos =
            gltf::readFloats(m_, position, quantized_ ? kQuantizedPositionRule : kPositionRule, who, file_);
        const size_t n = pos.size() / 3;
        out.positions.resize(n);
        for (size_t v = 0; v < n; ++v)
            out.positions[v] = glm::vec3(pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]);
        const auto sameCount = [&](int accessor, const AccessorRule& rule) {
            if (gltf::accessorCount(m_, accessor, rule, who, file_) != n)
                error(who + ": " + rule.usage + " has a different count than POSITION (" + str(n) + ")");
        };

        const size_t indices = readTriangles(src, who, n, out);
        if (out.faceVertexCounts.empty()) {
            skipped = indices < 3 ? "has " + str(indices) + " indices, too few for a triangle"
                                  : "has only degenerate triangles (a corner repeated), which dao drops";
            return false;
        }

        // Normals: given ones renormalised; missing or zero ones area-weighted from the faces.
        const int normal = attribute("NORMAL");
        std::vector<bool> needed(n, normal < 0);
        out.normals.assign(n, glm::vec3(0.0f));
        if (normal >= 0) {
            const AccessorRule& rule = quantized_ ? kQuantizedNormalRule : kNormalRule;
            sameCount(normal, rule);
            const std::vector<float> f = gltf::readFloats(m_, normal, rule, who, file_);
            for (size_t v = 0; v < n; ++v) {
                const glm::vec3 d(f[3 * v], f[3 * v + 1], f[3 * v + 2]);
                const float len = glm::length(d);
                if (len > 1e-12f && std::isfinite(len))
                    out.normals[v] = d / len;
                else
                    needed[v] = true;
            }
        }
        if (std::find(needed.begin(), needed.end(), true) != needed.end()) gltf::computeNormals(out, needed);

        // Influence sets JOINTS_n/WEIGHTS_n, n = 0, 1, ... while both are given.
        std::vector<std::vector<glm::uvec4>> jointSets;
        std::vector<std::vector<glm::vec4>> weightSets;
        for (int set = 0;; ++set) {
            const std::string jn = "JOINTS_" + std::to_string(set), wn = "WEIGHTS_" + std::to_string(set);
            const int joints = attribute(jn.c_str()), weights = attribute(wn.c_str());
            if ((joints < 0) != (weights < 0)) error(who + " has only one of " + jn + " and " + wn);
            if (joints < 0) break;
            if (set >= kMaxInfluenceSets)
                error(who + " has more than " + str(kMaxInfluenceSets) + " sets of joints and weights");
            influenceElements_ += n;
            if (influenceElements_ > kMaxInfluenceElements)
                error(who + ": the model's joints and weights hold more than " + str(kMaxInfluenceElements) +
                      " sets of four");
            AccessorRule jointRule = kJointsRule, weightRule = kWeightsRule;
            jointRule.usage = jn.c_str();
            weightRule.usage = wn.c_str();
            sameCount(joints, jointRule);
            sameCount(weights, weightRule);
            const std::vector<uint32_t> j = gltf::readUints(m_, joints, jointRule, who, file_);
            const std::vector<float> w = gltf::readFloats(m_, weights, weightRule, who, file_);
            jointSets.emplace_back(n);
            weightSets.emplace_back(n);
            for (size_t v = 0; v < n; ++v) {
                jointSets.back()[v] = glm::uvec4(j[4 * v], j[4 * v + 1], j[4 * v + 2], j[4 * v + 3]);
                weightSets.back()[v] = glm::vec4(w[4 * v], w[4 * v + 1], w[4 * v + 2], w[4 * v + 3]);
            }
        }
        if (!jointSets.empty()) {
            std::vector<glm::uvec4*> jv(jointSets.size());
            std::vector<glm::vec4*> wv(weightSets.size());
            for (size_t v = 0; v < n; ++v) {
                for (size_t set = 0; set < jointSets.size(); ++set) {
                    jv[set] = &jointSets[set][v];
                    wv[set] = &weightSets[set][v];
                }
                if (!gltf::repairWeights(jv, wv)) error(who + ": vertex " + str(v) + " has a negative weight");
            }
            out.joints = std::move(jointSets[0]);
            out.weights = std::move(weightSets[0]);
            out.moreJoints.assign(std::make_move_iterator(jointSets.begin() + 1), std::make_move_iterator(jointSets.end()));
            out.moreWeights.assign(std::make_move_iterator(weightSets.begin() + 1), std::make_move_iterator(weightSets.end()));
        } else if (skinned) {
            out.joints.assign(n, glm::uvec4(0));
            out.weights.assign(n, glm::vec4(1, 0, 0, 0));
        }

        gltf::importSurface(m_, src, s_, n, quantized_, who, file_, out);
        if (src.targets.size() > kMaxMorphTargets)
            error(who + " has " + str(src.targets.size()) + " morph targets; dao reads at most " + str(kMaxMorphTargets));
        for (size_t t = 0; t < src.targets.size(); ++t) {
            morphElements_ += n;
            if (morphElements_ > kMaxMorphElements)
                error(who + ": the model's morph targets hold more than " + str(kMaxMorphElements) + " displacements");
            std::vector<glm::vec3> delta(n, glm::vec3(0.0f));
            const auto it = src.targets[t].find("POSITION");
            if (it != src.targets[t].end()) {
                const std::string target = who + " morph target " + str(t);
                const AccessorRule& rule = quantized_ ? kQuantizedMorphPositionRule : kMorphPositionRule;
                if (gltf::accessorCount(m_, it->second, rule, target, file_) != n)
                    error(target + ": POSITION has a different count than the primitive's (" + str(n) + ")");
                const std::vector<float> f = gltf::readFloats(m_, it->second, rule, target, file_);
                for (size_t v = 0; v < n; ++v) delta[v] = glm::vec3(f[3 * v], f[3 * v + 1], f[3 * v + 2]);
            }
            out.morphTargets.push_back(std::move(delta));
        }
        return true;
    }

    // Returns the number of indices read (the vertex count when the primitive has none).
    size_t readTriangles(const tinygltf::Primitive& src, const std::string& who, size_t n, Primitive& out) {
        std::vector<uint32_t> idx;
        if (src.indices == -1) {
            idx.resize(n);
            std::iota(idx.begin(), idx.end(), 0u);
        } else {
            idx = gltf::readUints(m_, src.indices, kIndicesRule, who, file_);
            for (size_t i = 0; i < idx.size(); ++i)
                if (idx[i] >= n)
                    error(who + ": index " + std::to_string(idx[i]) + " (at " + str(i) +
                          ") is not below the vertex count " + str(n));
        }
        if (src.mode == TINYGLTF_MODE_TRIANGLES && idx.size() % 3 != 0)
            error(who + " has " + str(idx.size()) + " triangle indices, not a multiple of 3");
        gltf::appendTriangles(src.mode, idx, out);
        return idx.size();
    }

    void importAnimations() {
        for (size_t ai = 0; ai < m_.animations.size(); ++ai) {
            const tinygltf::Animation& src = m_.animations[ai];
            Animation dst;
            dst.name = src.name;
            // File sampler -> index in dst.samplers; samplers no kept channel uses are not imported.
            std::vector<int> remap(src.samplers.size(), -1);
            std::vector<int> components(src.samplers.size(), 0);
            for (size_t ci = 0; ci < src.channels.size(); ++ci) {
                const tinygltf::AnimationChannel& ch = src.channels[ci];
                const std::string who = "animation " + str(ai) + " channel " + str(ci);
                AnimationChannel out;
                if (ch.target_path == "weights")
                    out.path = AnimationPath::Weights;
                else if (ch.target_path == "translation")
                    out.path = AnimationPath::Translation;
                else if (ch.target_path == "rotation")
                    out.path = AnimationPath::Rotation;
                else if (ch.target_path == "scale")
                    out.path = AnimationPath::Scale;
                else
                    error(who + " has unknown target path '" + ch.target_path + "'");
                checkRange(ch.target_node, m_.nodes.size(), who, "node");
                checkRange(ch.sampler, src.samplers.size(), who, "sampler");
                const size_t si = size_t(ch.sampler);
                if (out.path == AnimationPath::Weights) {  // one output value per morph target and key
                    const int mesh = s_.nodes[size_t(ch.target_node)].mesh;
                    const size_t targets = mesh >= 0 ? s_.meshes[size_t(mesh)].weights.size() : 0;
                    if (targets == 0) continue;  // a node without morph targets: nothing to animate
                    const int comps = -int(targets);  // (negative: weights, in `components`)
                    if (remap[si] < 0) {
                        remap[si] = int(dst.samplers.size());
                        components[si] = comps;
                        dst.samplers.push_back(importWeightsSampler(
                            src.samplers[si], "animation " + str(ai) + " sampler " + str(si), targets));
                    } else if (components[si] != comps) {
                        error(who + " uses sampler " + str(si) + " for morph weights and another path");
                    }
                    out.node = ch.target_node;
                    out.sampler = remap[si];
                    dst.channels.push_back(out);
                    continue;
                }
                const int comps = out.path == AnimationPath::Rotation ? 4 : 3;
                if (remap[si] < 0) {
                    remap[si] = int(dst.samplers.size());
                    components[si] = comps;
                    dst.samplers.push_back(importSampler(
                        src.samplers[si], "animation " + str(ai) + " sampler " + str(si), comps));
                } else if (components[si] != comps) {
                    error(who + " uses sampler " + str(si) + " for both rotation and translation or scale");
                }
                out.node = ch.target_node;
                out.sampler = remap[si];
                dst.channels.push_back(out);
            }
            for (size_t k = 0; k < dst.samplers.size(); ++k) {
                const AnimationSampler& s = dst.samplers[k];
                dst.start = k == 0 ? s.times.front() : std::min(dst.start, s.times.front());
                dst.end = k == 0 ? s.times.back() : std::max(dst.end, s.times.back());
            }
            s_.animations.push_back(std::move(dst));
        }
    }

    Interpolation interpolationOf(const tinygltf::AnimationSampler& src, const std::string& who) const {
        if (src.interpolation == "LINEAR") return Interpolation::Linear;
        if (src.interpolation == "STEP") return Interpolation::Step;
        if (src.interpolation == "CUBICSPLINE") return Interpolation::CubicSpline;
        error(who + " has unknown interpolation '" + src.interpolation + "'");
    }

    // Key times: finite (readFloats) and non-decreasing.
    std::vector<float> keyTimes(const tinygltf::AnimationSampler& src, const std::string& who) const {
        std::vector<float> times = gltf::readFloats(m_, src.input, kTimesRule, who, file_);
        for (size_t k = 1; k < times.size(); ++k)
            if (times[k] < times[k - 1]) error(who + " has decreasing key times at key " + str(k));
        return times;
    }

    AnimationSampler importWeightsSampler(const tinygltf::AnimationSampler& src, const std::string& who, size_t targets) {
        AnimationSampler out;
        out.interpolation = interpolationOf(src, who);
        out.times = keyTimes(src, who);
        out.weightCount = targets;
        out.weights = gltf::readFloats(m_, src.output, kWeightsOutputRule, who, file_);
        const size_t expected = out.times.size() * (out.interpolation == Interpolation::CubicSpline ? 3 : 1) * targets;
        if (out.weights.size() != expected)
            error(who + " has " + str(out.weights.size()) + " output values for " + str(out.times.size()) + " keys of " +
                  str(targets) + " morph weights");
        return out;
    }

    AnimationSampler importSampler(const tinygltf::AnimationSampler& src, const std::string& who, int comps) {
        AnimationSampler out;
        out.interpolation = interpolationOf(src, who);
        out.times = keyTimes(src, who);
        const bool cubic = out.interpolation == Interpolation::CubicSpline;
        const std::vector<float> f =
            gltf::readFloats(m_, src.output, comps == 4 ? kRotationOutputRule : kVec3OutputRule, who, file_);
        const size_t expected = out.times.size() * (cubic ? 3 : 1);
        if (f.size() != expected * size_t(comps))
            error(who + " has " + str(f.size() / size_t(comps)) + " output values for " +
                  str(out.times.size()) + " keys");
        out.values.resize(expected);
        for (size_t k = 0; k < expected; ++k) {
            glm::vec4 v(f[k * size_t(comps)], f[k * size_t(comps) + 1], f[k * size_t(comps) + 2],
                        comps == 4 ? f[k * 4 + 3] : 0.0f);
            // Rotation keys are unit quaternions (normalized integer keys only approximately so);
            // cubic-spline tangents are not, and the sampled result is normalised instead.
            if (comps == 4 && !cubic) {
                const float len = glm::length(v);
                if (!(len > 1e-6f) || !std::isfinite(len))
                    error(who + " has a zero or huge rotation at key " + str(k));
                v /= len;
            }
            out.values[k] = v;
        }
        return out;
    }

    void chooseRoots() {
        int scene = -1;
        if (m_.defaultScene != -1) {
            checkRange(m_.defaultScene, m_.scenes.size(), "the default scene", "scene");
            scene = m_.defaultScene;
        } else if (!m_.scenes.empty()) {
            scene = 0;
        }
        if (scene < 0) {  // no scene given: show every root node
            for (size_t i = 0; i < s_.nodes.size(); ++i)
                if (s_.nodes[i].parent < 0) s_.roots.push_back(int(i));
            return;
        }
        const tinygltf::Scene& src = m_.scenes[size_t(scene)];
        const std::string who = "scene " + std::to_string(scene);
        s_.name = src.name;
        std::vector<bool> listed(s_.nodes.size(), false);
        for (int node : src.nodes) {
            checkRange(node, s_.nodes.size(), who, "node");
            if (s_.nodes[size_t(node)].parent >= 0)
                error(who + " lists node " + std::to_string(node) + ", which has a parent");
            if (listed[size_t(node)]) error(who + " lists node " + std::to_string(node) + " twice");
            listed[size_t(node)] = true;
            s_.roots.push_back(node);
        }
    }

    const tinygltf::Model& m_;
    const std::string& file_;
    bool quantized_ = false;
    size_t morphElements_ = 0;      // morph displacements read so far (kMaxMorphElements)
    size_t influenceElements_ = 0;  // sets of four joints and weights read so far (kMaxInfluenceElements)
    std::vector<std::vector<std::string>> skipped_;  // per mesh: why each skipped primitive was skipped
    Scene s_;
};

}  // namespace

Scene loadGltf(const std::string& path, const LoadOptions& options) {
    tinygltf::Model model;
    gltf::parseFile(path, model, options.allowExternalFiles);
    return Importer(model, path).run();
}

Scene loadGltfFromMemory(const void* data, size_t size, const std::string& name) {
    if (size > 0xFFFFFFFFu) gltf::fail(name, "larger than 4 GiB");
    tinygltf::Model model;
    gltf::parseMemory(static_cast<const unsigned char*>(data), size, name, model);
    return Importer(model, name).run();
}

}  // namespace dao
