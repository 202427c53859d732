// Which surfaces cast from both faces: open sheets, found per connected component by asking
// whether the surface has a far side (see openSheetVertices in dao/geometry.h).
#include <algorithm>
#include <numeric>

#include "dao/geometry.h"

namespace dao {
namespace {

// Union-find over the vertices of one part.
struct Components {
    std::vector<uint32_t> parent;
    explicit Components(uint32_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
    uint32_t find(uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    }
    void join(uint32_t a, uint32_t b) {
        a = find(a);
        b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

struct Triangle {
    glm::dvec3 a, b, c;
    uint32_t face;  // the cage face it comes from (its fan)
};

// Moller-Trumbore: the ray's parameter at the triangle, or a negative value when it misses.
double intersect(const glm::dvec3& origin, const glm::dvec3& dir, const Triangle& t) {
    const glm::dvec3 e1 = t.b - t.a, e2 = t.c - t.a;
    const glm::dvec3 p = glm::cross(dir, e2);
    const double det = glm::dot(e1, p);
    if (std::abs(det) < 1e-300) return -1.0;
    const glm::dvec3 s = origin - t.a;
    const double u = glm::dot(s, p) / det;
    if (u < 0.0 || u > 1.0) return -1.0;
    const glm::dvec3 q = glm::cross(s, e1);
    const double v = glm::dot(dir, q) / det;
    if (v < 0.0 || u + v > 1.0) return -1.0;
    return glm::dot(e2, q) / det;
}

// One component of a part: its faces (indices into the part's face list) and triangles.
struct Component {
    std::vector<uint32_t> faces;
    std::vector<Triangle> triangles;
    glm::dvec3 lo{INFINITY}, hi{-INFINITY};
};

// The area-weighted share of sampled faces whose ray along -normal, from the face's centre, meets
// another face of the same component.
double farSideShare(const Component& c, const std::vector<glm::dvec3>& centres, const std::vector<glm::dvec3>& areaNormals) {
    const double size = glm::length(c.hi - c.lo);
    const double eps = 1e-6 * size;
    const size_t samples = std::min<size_t>(c.faces.size(), kFacingSamples);
    double hit = 0.0, total = 0.0;
    for (size_t k = 0; k < samples; ++k) {
        const uint32_t face = c.faces[(2 * k + 1) * c.faces.size() / (2 * samples)];
        const double area = glm::length(areaNormals[face]);
        if (!(area > 0.0)) continue;
        const glm::dvec3 dir = -areaNormals[face] / area;
        const glm::dvec3 origin = centres[face] + eps * dir;
        bool found = false;
        for (const Triangle& t : c.triangles) {
            if (t.face == face) continue;
            if (intersect(origin, dir, t) > eps) {
                found = true;
                break;
            }
        }
        total += area;
        if (found) hit += area;
    }
    return total > 0.0 ? hit / total : 1.0;
}

}  // namespace

std::vector<uint8_t> openSheetVertices(const Cage& cage) {
    std::vector<uint8_t> sheet(cage.vertices.size(), 0);
    for (const CagePart& part : cage.parts) {
        auto position = [&](uint32_t local) { return glm::dvec3(glm::vec3(cage.vertices[part.firstVertex + local].restPosition)); };
        Components components(part.vertexCount);
        std::vector<size_t> firstIndex(part.faceCount);
        size_t cursor = part.firstFaceIndex;
        for (uint32_t f = 0; f < part.faceCount; ++f) {
            firstIndex[f] = cursor;
            const uint32_t n = cage.faceVertexCounts[part.firstFace + f];
            for (uint32_t k = 1; k < n; ++k)
                components.join(cage.faceVertexIndices[cursor], cage.faceVertexIndices[cursor + k]);
            cursor += n;
        }
        // Faces by component (the root vertex of their first corner), centres and area normals
        // (Newell: the sum of the fan's cross products).
        std::vector<uint32_t> componentOfRoot(part.vertexCount, DAO_NO_VERTEX);
        std::vector<Component> list;
        std::vector<glm::dvec3> centres(part.faceCount), areaNormals(part.faceCount);
        for (uint32_t f = 0; f < part.faceCount; ++f) {
            const uint32_t n = cage.faceVertexCounts[part.firstFace + f];
            const uint32_t* idx = cage.faceVertexIndices.data() + firstIndex[f];
            const uint32_t root = components.find(idx[0]);
            if (componentOfRoot[root] == DAO_NO_VERTEX) {
                componentOfRoot[root] = uint32_t(list.size());
                list.emplace_back();
            }
            Component& c = list[componentOfRoot[root]];
            c.faces.push_back(f);
            glm::dvec3 centre(0.0), areaNormal(0.0);
            for (uint32_t k = 0; k < n; ++k) {
                centre += position(idx[k]);
                c.lo = glm::min(c.lo, position(idx[k]));
                c.hi = glm::max(c.hi, position(idx[k]));
            }
            for (uint32_t k = 1; k + 1 < n; ++k) {
                const Triangle t{position(idx[0]), position(idx[k]), position(idx[k + 1]), f};
                areaNormal += 0.5 * glm::cross(t.b - t.a, t.c - t.a);
                c.triangles.push_back(t);
            }
            centres[f] = centre / double(n);
            areaNormals[f] = areaNormal;
        }
        std::vector<uint8_t> componentSheet(list.size());
        for (size_t i = 0; i < list.size(); ++i)
            componentSheet[i] = farSideShare(list[i], centres, areaNormals) < 0.5 ? 1 : 0;
        for (uint32_t v = 0; v < part.vertexCount; ++v) {
            const uint32_t c = componentOfRoot[components.find(v)];
            if (c != DAO_NO_VERTEX) sheet[part.firstVertex + v] = componentSheet[c];
        }
    }
    return sheet;
}

}  // namespace dao
