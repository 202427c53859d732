// The near field's polygons (Refinement::nearPolygons): the refined faces, with pairs of adjacent,
// nearly coplanar triangles joined into quads, each polygon owned by one of its corners.
//
// Lambert's formula sums over a polygon's boundary, so a quad made of two triangles that share an
// edge has the form factor of the two triangles together (the shared edge is walked once each way
// and cancels) wherever both face the receiver the same way. A near leaf of a triangle mesh (Loop
// refinement) then casts about one polygon instead of two: the near field costs half the loads
// and about two thirds of the arithmetic.
#include <cmath>
#include <unordered_map>

#include "dao/geometry.h"
#include "shared.h"

namespace dao {

namespace {

uint64_t directedEdge(uint32_t from, uint32_t to) { return (uint64_t(from) << 32) | to; }

// Unit normal of a triangle in the rest pose (zero when degenerate).
glm::vec3 triangleNormal(const std::vector<glm::vec3>& rest, glm::uvec4 f) {
    const glm::vec3 n = glm::cross(rest[f.y] - rest[f.x], rest[f.z] - rest[f.x]);
    const float len = glm::length(n);
    return len > 0.0f ? n / len : glm::vec3(0.0f);
}

}  // namespace

void buildNearPolygons(Refinement& r, const std::vector<glm::vec3>& rest) {
    // Each triangle's directed edges: its neighbour across edge (a, b) holds (b, a) when both are
    // wound the same way (a surface with a consistent orientation).
    std::unordered_map<uint64_t, uint32_t> triangleOfEdge;
    triangleOfEdge.reserve(r.faces.size() * 3);
    for (uint32_t fi = 0; fi < r.faces.size(); ++fi) {
        const glm::uvec4 f = r.faces[fi];
        if (f.w != DAO_NO_VERTEX) continue;
        for (int k = 0; k < 3; ++k) triangleOfEdge[directedEdge(f[k], f[(k + 1) % 3])] = fi;
    }
    // Only triangle meshes (Loop parts) pair: a Catmull-Clark part keeps its faces, and their
    // owners, as they are (at level 0 its cage may mix in triangles).
    std::vector<uint8_t> pairable(r.faces.size(), 0);
    for (const RefinedPart& part : r.parts)
        if (part.scheme == Scheme::Loop)
            for (uint32_t f = part.firstFace; f < part.firstFace + part.faceCount; ++f) pairable[f] = 1;
    // Greedy, in face order: an unpaired triangle joins its most coplanar unpaired neighbour.
    std::vector<uint8_t> paired(r.faces.size(), 0);
    r.nearPolygons.clear();
    r.nearPolygons.reserve(r.faces.size());
    for (uint32_t fi = 0; fi < r.faces.size(); ++fi) {
        const glm::uvec4 f = r.faces[fi];
        if (paired[fi]) continue;
        paired[fi] = 1;
        if (f.w != DAO_NO_VERTEX || !pairable[fi]) {
            r.nearPolygons.push_back(f);
            continue;
        }
        const glm::vec3 n = triangleNormal(rest, f);
        int bestEdge = -1;
        uint32_t best = 0;
        float bestCos = kNearPairCosine;
        for (int k = 0; k < 3 && glm::dot(n, n) > 0.0f; ++k) {
            const auto it = triangleOfEdge.find(directedEdge(f[(k + 1) % 3], f[k]));
            if (it == triangleOfEdge.end() || paired[it->second] || !pairable[it->second]) continue;
            const float c = glm::dot(n, triangleNormal(rest, r.faces[it->second]));
            if (c > bestCos) {
                bestCos = c;
                bestEdge = k;
                best = it->second;
            }
        }
        if (bestEdge < 0) {
            r.nearPolygons.push_back(f);
            continue;
        }
        paired[best] = 1;
        // Triangle a -> b -> c and its neighbour over (b, a) with third corner w: the boundary of
        // both together is a -> w -> b -> c.
        const uint32_t a = f[bestEdge], b = f[(bestEdge + 1) % 3], c = f[(bestEdge + 2) % 3];
        const glm::uvec4 g = r.faces[best];
        const uint32_t w = g.x != a && g.x != b ? g.x : g.y != a && g.y != b ? g.y : g.z;
        r.nearPolygons.push_back({a, w, b, c | DAO_JOINED_QUAD_BIT});
    }
    // Owners, in polygon order: the corner that owns the fewest polygons so far (the first such
    // corner on a tie), which on a regular grid gives every inner vertex one polygon. A joined quad
    // goes to an end of its shared edge (corner 0 or 2), nearest its middle: a leaf's polygons
    // cast when the leaf is near, so they should lie about it (measured: docs/PERFORMANCE.md).
    std::vector<uint32_t> owner(r.nearPolygons.size()), owned(r.vertexCount(), 0);
    for (uint32_t pi = 0; pi < r.nearPolygons.size(); ++pi) {
        const glm::uvec4 p = r.nearPolygons[pi];
        const bool joined = p.w != DAO_NO_VERTEX && (p.w & DAO_JOINED_QUAD_BIT) != 0;
        uint32_t chosen = p.x;
        for (uint32_t k = 1; k < 4; ++k) {
            const uint32_t corner = shader::nearCorner(p, k);
            if (corner != DAO_NO_VERTEX && (!joined || k == 2) && owned[corner] < owned[chosen]) chosen = corner;
        }
        owner[pi] = chosen;
        owned[chosen]++;
    }
    r.ownedRanges.assign(r.vertexCount(), shader::AdjacencyRange{0, 0});
    uint32_t offset = 0;
    for (uint32_t v = 0; v < r.vertexCount(); ++v) {
        r.ownedRanges[v] = {offset, 0};
        offset += owned[v];
    }
    r.ownedPolygons.resize(offset);
    for (uint32_t pi = 0; pi < r.nearPolygons.size(); ++pi) {
        shader::AdjacencyRange& range = r.ownedRanges[owner[pi]];
        r.ownedPolygons[range.begin + range.count++] = r.nearPolygons[pi];
    }
}

}  // namespace dao
