// Control cage: welding, concatenation over instances, the scene palette and CPU skinning.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <unordered_map>

#include "dao/error.h"
#include "dao/geometry.h"

namespace dao {

namespace {

struct PositionKey {
    uint32_t x, y, z;
    bool operator==(const PositionKey& o) const { return x == o.x && y == o.y && z == o.z; }
};

struct PositionKeyHash {
    size_t operator()(const PositionKey& k) const {
        uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
        h ^= (h >> 29) ^ (k.y * 0xBF58476D1CE4E5B9ull);
        h ^= (h >> 31) ^ (k.z * 0x94D049BB133111EBull);
        return static_cast<size_t>(h);
    }
};

PositionKey keyOf(glm::vec3 p) {
    p += glm::vec3(0.0f);  // -0.0 + 0.0 = +0.0: a mirrored model's seam at x = 0 welds
    PositionKey k;
    std::memcpy(&k.x, &p.x, 4);
    std::memcpy(&k.y, &p.y, 4);
    std::memcpy(&k.z, &p.z, 4);
    return k;
}

// What the cage holds at most over all instances (each instance copies its mesh's data).
constexpr size_t kMaxCageMorphDeltas = size_t(1) << 26;
constexpr size_t kMaxCageInfluences = size_t(1) << 26;

// A face corner's value, keyed by its welded vertex and the bits of what it carries.
struct ValueKey {
    uint32_t vertex;
    uint32_t bits[6];
    bool operator==(const ValueKey& o) const { return vertex == o.vertex && std::memcmp(bits, o.bits, sizeof bits) == 0; }
};

struct ValueKeyHash {
    size_t operator()(const ValueKey& k) const {
        uint64_t h = k.vertex * 0x9E3779B97F4A7C15ull;
        for (uint32_t b : k.bits) h = (h ^ b) * 0xBF58476D1CE4E5B9ull;
        return static_cast<size_t>(h ^ (h >> 31));
    }
};

ValueKey valueKeyOf(uint32_t vertex, const SurfaceValue& v) {
    ValueKey k{vertex, {}};
    const float f[6] = {v.uv.x + 0.0f, v.uv.y + 0.0f, v.color.r + 0.0f, v.color.g + 0.0f, v.color.b + 0.0f, v.color.a + 0.0f};
    std::memcpy(k.bits, f, sizeof f);
    return k;
}

// Welds one primitive into `cage` as a new part. `mirrored`: the instance's transform turns
// space inside out, so its faces are wound the other way round (glTF: a negative determinant
// makes the winding clockwise).
void addPart(Cage& cage, const Primitive& prim, int instance, int mesh, int primitive, uint32_t paletteBase,
             bool skinned, int texture, uint32_t morphBase, bool mirrored) {
    // 0. Coordinates whose squares overflow a float make every area and distance infinite.
    for (const glm::vec3& p : prim.positions)
        if (!(std::abs(p.x) <= 1e15f && std::abs(p.y) <= 1e15f && std::abs(p.z) <= 1e15f))
            throw InputError("mesh " + std::to_string(mesh) + " primitive " + std::to_string(primitive) +
                             " has a POSITION beyond +-1e15");
    // 1. weld: original vertex -> first vertex with the same position bits and the same morph
    //    displacements (closed lips or eyelids touch at rest but must open apart).
    const size_t n = prim.positions.size();
    const auto sameMorph = [&](size_t a, size_t b) {
        for (const std::vector<glm::vec3>& target : prim.morphTargets)
            if (target[a] != target[b]) return false;
        return true;
    };
    // The morph displacements' bits hashed into the key keep a pile of vertices at one position
    // from a quadratic scan; vertices in one bucket are still compared exactly.
    const auto morphHash = [&](size_t i) {
        uint64_t h = 0;
        for (const std::vector<glm::vec3>& target : prim.morphTargets) h = h * 0x100000001B3ull ^ std::hash<float>{}(target[i].x + 0.0f) ^
                                                                              (std::hash<float>{}(target[i].y + 0.0f) << 1) ^
                                                                              (std::hash<float>{}(target[i].z + 0.0f) << 2);
        return h;
    };
    std::vector<uint32_t> weldedOf(n);
    std::unordered_map<PositionKey, std::vector<uint32_t>, PositionKeyHash> first;  // key -> its welded vertices
    first.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        PositionKey key = keyOf(prim.positions[i]);
        key.x ^= static_cast<uint32_t>(prim.morphTargets.empty() ? 0 : morphHash(i));  // (equal keys still compare)
        std::vector<uint32_t>& candidates = first[key];
        const auto same = std::find_if(candidates.begin(), candidates.end(), [&](uint32_t c) {
            return prim.positions[c] + glm::vec3(0.0f) == prim.positions[i] + glm::vec3(0.0f) && sameMorph(c, i);
        });
        if (same != candidates.end()) {
            weldedOf[i] = *same;
        } else {
            weldedOf[i] = static_cast<uint32_t>(i);
            candidates.push_back(static_cast<uint32_t>(i));
        }
    }
    // 2. faces over welded vertices; drop those that repeat a vertex.
    std::vector<uint32_t> counts, indices;
    std::vector<uint8_t> kept;  // per face of the primitive
    size_t cursor = 0;
    for (uint32_t c : prim.faceVertexCounts) {
        bool degenerate = false;
        for (uint32_t a = 0; a < c && !degenerate; ++a)
            for (uint32_t b = a + 1; b < c; ++b)
                if (weldedOf[prim.faceVertexIndices[cursor + a]] == weldedOf[prim.faceVertexIndices[cursor + b]]) {
                    degenerate = true;
                    break;
                }
        kept.push_back(!degenerate);
        if (!degenerate) {
            counts.push_back(c);
            for (uint32_t a = 0; a < c; ++a) indices.push_back(weldedOf[prim.faceVertexIndices[cursor + a]]);
        }
        cursor += c;
    }
    if (counts.empty()) return;
    // 3. compact to referenced vertices, numbered in order of first use.
    std::vector<uint32_t> local(n, DAO_NO_VERTEX);
    CagePart part;
    part.instance = instance;
    part.mesh = mesh;
    part.primitive = primitive;
    part.firstVertex = static_cast<uint32_t>(cage.vertices.size());
    part.firstFace = static_cast<uint32_t>(cage.faceVertexCounts.size());
    part.firstFaceIndex = static_cast<uint32_t>(cage.faceVertexIndices.size());
    part.baseColor = prim.baseColor;
    part.texture = prim.texcoords.empty() ? -1 : texture;
    part.mirrored = mirrored;
    // Face-varying values: one per distinct (welded vertex, uv, colour) of the part's corners.
    const bool hasValues = !prim.texcoords.empty() || !prim.colors.empty();
    part.firstValue = static_cast<uint32_t>(cage.values.size());
    std::vector<uint32_t> valueIndices;
    if (hasValues) {
        std::unordered_map<ValueKey, uint32_t, ValueKeyHash> valueOf;
        size_t corner = 0;
        for (size_t f = 0; f < prim.faceVertexCounts.size(); ++f) {
            const uint32_t c = prim.faceVertexCounts[f];
            for (uint32_t a = 0; a < c && kept[f]; ++a) {
                const uint32_t o = prim.faceVertexIndices[corner + a];
                SurfaceValue value;
                if (!prim.texcoords.empty()) value.uv = prim.texcoords[o];
                value.color = prim.baseColor * (prim.colors.empty() ? glm::vec4(1.0f) : prim.colors[o]);
                auto it = valueOf.emplace(valueKeyOf(weldedOf[o], value), part.valueCount).first;
                if (it->second == part.valueCount) {
                    cage.values.push_back(value);
                    part.valueCount++;
                }
                valueIndices.push_back(it->second);
            }
            corner += c;
        }
    } else {
        valueIndices.assign(indices.size(), 0u);
    }
    if (mirrored) {  // counter-clockwise again in world space: each face's corners after the first reversed
        size_t at = 0;
        for (uint32_t c : counts) {
            std::reverse(indices.begin() + at + 1, indices.begin() + at + c);
            std::reverse(valueIndices.begin() + at + 1, valueIndices.begin() + at + c);
            at += c;
        }
    }
    for (uint32_t& v : indices) {
        if (local[v] == DAO_NO_VERTEX) {
            local[v] = part.vertexCount++;
            shader::CageVertex cv;
            cv.restPosition = glm::vec4(prim.positions[v], 1.0f);
            if (skinned && !prim.joints.empty()) {
                cv.joints = prim.joints[v] + glm::uvec4(paletteBase);
                cv.weights = prim.weights[v];
            } else {
                cv.joints = glm::uvec4(paletteBase);
                cv.weights = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
            }
            cage.vertices.push_back(cv);
            shader::InfluenceRange more{static_cast<uint32_t>(cage.influences.size()), 0};
            if (skinned)
                for (size_t set = 0; set < prim.moreJoints.size(); ++set)
                    for (int c = 0; c < 4; ++c)
                        if (prim.moreWeights[set][v][c] != 0.0f) {
                            cage.influences.push_back({prim.moreJoints[set][v][c] + paletteBase, prim.moreWeights[set][v][c]});
                            more.count++;
                        }
            cage.influenceRanges.push_back(more);
            if (cage.influences.size() > kMaxCageInfluences || cage.morphDeltas.size() > kMaxCageMorphDeltas)
                throw InputError("the scene's instances hold more than " + std::to_string(kMaxCageMorphDeltas) +
                                 " morph displacements or " + std::to_string(kMaxCageInfluences) +
                                 " influences beyond four");
            shader::MorphRange range{static_cast<uint32_t>(cage.morphDeltas.size()), 0};
            for (size_t t = 0; t < prim.morphTargets.size(); ++t) {
                const glm::vec3 d = prim.morphTargets[t][v];
                if (d == glm::vec3(0.0f)) continue;
                cage.morphDeltas.push_back({d, morphBase + static_cast<uint32_t>(t)});
                range.count++;
            }
            cage.morphRanges.push_back(range);
        }
        v = local[v];
    }
    part.faceCount = static_cast<uint32_t>(counts.size());
    cage.faceVertexCounts.insert(cage.faceVertexCounts.end(), counts.begin(), counts.end());
    cage.faceVertexIndices.insert(cage.faceVertexIndices.end(), indices.begin(), indices.end());
    cage.faceValueIndices.insert(cage.faceValueIndices.end(), valueIndices.begin(), valueIndices.end());
    cage.parts.push_back(part);
}

// The cage texture of the primitive's base colour texture (added on first use; its image too, once).
int cageTexture(const Scene& scene, const Primitive& prim, Cage& cage, std::unordered_map<int, int>& textureOf,
                std::unordered_map<int, uint32_t>& imageOf) {
    if (prim.material < 0 || size_t(prim.material) >= scene.materials.size()) return -1;
    const int texture = scene.materials[size_t(prim.material)].baseColorTexture;
    if (texture < 0 || size_t(texture) >= scene.textures.size()) return -1;
    const int image = scene.textures[size_t(texture)].image;
    if (image < 0 || size_t(image) >= scene.images.size() || scene.images[size_t(image)].rgba.empty()) return -1;
    auto it = textureOf.find(texture);
    if (it != textureOf.end()) return it->second;
    auto known = imageOf.find(image);
    if (known == imageOf.end()) {
        known = imageOf.emplace(image, static_cast<uint32_t>(cage.images.size())).first;
        cage.images.push_back(scene.images[size_t(image)]);
    }
    cage.textures.push_back({known->second, scene.textures[size_t(texture)].sampler});
    return textureOf[texture] = static_cast<int>(cage.textures.size()) - 1;
}

}  // namespace

Cage buildCage(const Scene& scene) {
    Cage cage;
    std::unordered_map<int, int> textureOf;       // scene texture -> cage texture
    std::unordered_map<int, uint32_t> imageOf;  // scene image -> cage image
    cage.instances = sceneInstances(scene);
    // A static instance sits where its node's world matrix puts it; one that mirrors (negative
    // determinant, at the rest pose) gets its winding reversed. A skinned instance's joints are
    // taken as they come.
    const std::vector<glm::mat4> rest = poseNodes(scene, -1, 0.0f);
    for (size_t i = 0; i < cage.instances.size(); ++i) {
        const Instance& inst = cage.instances[i];
        const uint32_t base = cage.paletteSize;
        cage.paletteBase.push_back(base);
        const bool skinned = inst.skin >= 0;
        cage.paletteSize += skinned ? static_cast<uint32_t>(scene.skins[inst.skin].joints.size()) : 1u;
        const Mesh& mesh = scene.meshes[inst.mesh];
        cage.morphBase.push_back(cage.morphTargetCount);
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const Primitive& prim = mesh.primitives[p];
            const bool mirrored = !skinned && inst.node >= 0 && size_t(inst.node) < rest.size() &&
                                  glm::determinant(glm::mat3(rest[size_t(inst.node)])) < 0.0f;
            addPart(cage, prim, static_cast<int>(i), inst.mesh, static_cast<int>(p), base, skinned,
                    prim.texcoords.empty() ? -1 : cageTexture(scene, prim, cage, textureOf, imageOf), cage.morphTargetCount,
                    mirrored);
        }
        cage.morphTargetCount += static_cast<uint32_t>(mesh.weights.size());
    }
    if (cage.parts.empty()) throw InputError("the scene has no drawable triangles");
    return cage;
}

std::vector<glm::mat4> scenePalette(const Scene& scene, const Cage& cage, const std::vector<glm::mat4>& world) {
    std::vector<glm::mat4> palette;
    palette.reserve(cage.paletteSize);
    for (const Instance& inst : cage.instances) {
        std::vector<glm::mat4> p = instancePalette(scene, inst, world);
        palette.insert(palette.end(), p.begin(), p.end());
    }
    return palette;
}

std::vector<float> sceneMorphWeights(const Cage& cage, const std::vector<std::vector<float>>& nodeWeights) {
    std::vector<float> out(cage.morphTargetCount, 0.0f);
    for (size_t i = 0; i < cage.instances.size(); ++i) {
        const int node = cage.instances[i].node;
        if (node < 0 || size_t(node) >= nodeWeights.size()) continue;
        const std::vector<float>& w = nodeWeights[size_t(node)];
        for (size_t t = 0; t < w.size() && cage.morphBase[i] + t < out.size(); ++t) out[cage.morphBase[i] + t] = w[t];
    }
    return out;
}

std::vector<glm::vec3> skinCage(const Cage& cage, const std::vector<glm::mat4>& palette,
                                const std::vector<float>& morphWeights) {
    std::vector<glm::vec3> out(cage.vertices.size());
    for (size_t i = 0; i < out.size(); ++i) {
        const shader::CageVertex& v = cage.vertices[i];
        glm::vec3 rest(v.restPosition);
        if (!morphWeights.empty() && i < cage.morphRanges.size()) {
            const shader::MorphRange r = cage.morphRanges[i];
            for (uint32_t k = r.begin; k < r.begin + r.count; ++k)
                rest += morphWeights.at(cage.morphDeltas[k].target) * cage.morphDeltas[k].delta;
        }
        glm::vec3 p = skinPoint(palette, v.joints, v.weights, rest);
        if (i < cage.influenceRanges.size()) {  // the influences beyond four, in the skin pass's order
            const shader::InfluenceRange r = cage.influenceRanges[i];
            for (uint32_t k = r.begin; k < r.begin + r.count; ++k)
                p += glm::vec3(cage.influences[k].weight * (palette.at(cage.influences[k].joint) * glm::vec4(rest, 1.0f)));
        }
        out[i] = p;
    }
    return out;
}

}  // namespace dao
