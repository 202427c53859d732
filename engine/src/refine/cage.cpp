// Control cage: welding, concatenation over instances, the scene palette and CPU skinning.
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

// Welds one primitive into `cage` as a new part.
void addPart(Cage& cage, const Primitive& prim, int instance, int mesh, int primitive, uint32_t paletteBase,
             bool skinned) {
    // 0. Coordinates whose squares overflow a float make every area and distance infinite.
    for (const glm::vec3& p : prim.positions)
        if (!(std::abs(p.x) <= 1e15f && std::abs(p.y) <= 1e15f && std::abs(p.z) <= 1e15f))
            throw InputError("mesh " + std::to_string(mesh) + " primitive " + std::to_string(primitive) +
                             " has a POSITION beyond +-1e15");
    // 1. weld: original vertex -> first vertex with the same position bits.
    const size_t n = prim.positions.size();
    std::vector<uint32_t> weldedOf(n);
    std::unordered_map<PositionKey, uint32_t, PositionKeyHash> first;
    first.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        auto it = first.emplace(keyOf(prim.positions[i]), static_cast<uint32_t>(i)).first;
        weldedOf[i] = it->second;
    }
    // 2. faces over welded vertices; drop those that repeat a vertex.
    std::vector<uint32_t> counts, indices;
    size_t cursor = 0;
    for (uint32_t c : prim.faceVertexCounts) {
        bool degenerate = false;
        for (uint32_t a = 0; a < c && !degenerate; ++a)
            for (uint32_t b = a + 1; b < c; ++b)
                if (weldedOf[prim.faceVertexIndices[cursor + a]] == weldedOf[prim.faceVertexIndices[cursor + b]]) {
                    degenerate = true;
                    break;
                }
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
        }
        v = local[v];
    }
    part.faceCount = static_cast<uint32_t>(counts.size());
    cage.faceVertexCounts.insert(cage.faceVertexCounts.end(), counts.begin(), counts.end());
    cage.faceVertexIndices.insert(cage.faceVertexIndices.end(), indices.begin(), indices.end());
    cage.parts.push_back(part);
}

}  // namespace

Cage buildCage(const Scene& scene) {
    Cage cage;
    cage.instances = sceneInstances(scene);
    for (size_t i = 0; i < cage.instances.size(); ++i) {
        const Instance& inst = cage.instances[i];
        const uint32_t base = cage.paletteSize;
        cage.paletteBase.push_back(base);
        const bool skinned = inst.skin >= 0;
        cage.paletteSize += skinned ? static_cast<uint32_t>(scene.skins[inst.skin].joints.size()) : 1u;
        const Mesh& mesh = scene.meshes[inst.mesh];
        for (size_t p = 0; p < mesh.primitives.size(); ++p)
            addPart(cage, mesh.primitives[p], static_cast<int>(i), inst.mesh, static_cast<int>(p), base, skinned);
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

std::vector<glm::vec3> skinCage(const Cage& cage, const std::vector<glm::mat4>& palette) {
    std::vector<glm::vec3> out(cage.vertices.size());
    for (size_t i = 0; i < out.size(); ++i) {
        const shader::CageVertex& v = cage.vertices[i];
        out[i] = skinPoint(palette, v.joints, v.weights, glm::vec3(v.restPosition));
    }
    return out;
}

}  // namespace dao
