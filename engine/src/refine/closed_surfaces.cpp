// Closed surfaces for the raster pass: the triangles whose back faces nobody outside can see
// (closedOutwardTriangles), and the draws split by it (splitClosedDraws).
#include <algorithm>
#include <cmath>
#include <numeric>

#include "dao/geometry.h"

namespace dao {
namespace {

bool finite(const glm::vec3& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z); }

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
    while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
    }
    return x;
}

}  // namespace

std::vector<uint8_t> closedOutwardTriangles(const std::vector<uint32_t>& triangleVertices,
                                            const std::vector<glm::vec3>& positions) {
    const size_t count = triangleVertices.size() / 3;
    // Every edge of every triangle, directed as the triangle winds it, sorted by its end points.
    struct Edge {
        uint32_t lo, hi;
        uint32_t triangle;
        bool forward;  // lo -> hi
    };
    std::vector<Edge> edges;
    edges.reserve(3 * count);
    std::vector<uint32_t> parent(count);
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<uint8_t> broken(count, 0);  // a triangle that makes its component open
    for (uint32_t t = 0; t < count; ++t) {
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = triangleVertices[3 * t + k], b = triangleVertices[3 * t + (k + 1) % 3];
            if (a == b || a >= positions.size() || b >= positions.size() || !finite(positions[a])) broken[t] = 1;
            edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
        }
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
        return x.lo != y.lo ? x.lo < y.lo : x.hi != y.hi ? x.hi < y.hi : x.triangle < y.triangle;
    });
    // Closed and consistently wound: each edge is used by exactly two triangles, once each way.
    for (size_t i = 0; i < edges.size();) {
        size_t j = i + 1;
        while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
        for (size_t k = i + 1; k < j; ++k)
            parent[findRoot(parent, edges[k].triangle)] = findRoot(parent, edges[i].triangle);
        if (j - i != 2 || edges[i].forward == edges[i + 1].forward) broken[edges[i].triangle] = 1;
        i = j;
    }
    // Per component: open or not, and its signed volume (positive when the faces wind outwards).
    glm::dvec3 centre(0.0);  // (of the finite positions: the volume does not depend on it, its rounding does)
    size_t finiteCount = 0;
    for (const glm::vec3& p : positions)
        if (finite(p)) {
            centre += glm::dvec3(p);
            ++finiteCount;
        }
    if (finiteCount > 0) centre /= double(finiteCount);
    std::vector<uint8_t> open(count, 0);
    std::vector<double> volume(count, 0.0);
    for (uint32_t t = 0; t < count; ++t) {
        const uint32_t root = findRoot(parent, t);
        if (broken[t]) open[root] = 1;
        if (open[root]) continue;
        const glm::dvec3 a = glm::dvec3(positions[triangleVertices[3 * t]]) - centre;
        const glm::dvec3 b = glm::dvec3(positions[triangleVertices[3 * t + 1]]) - centre;
        const glm::dvec3 c = glm::dvec3(positions[triangleVertices[3 * t + 2]]) - centre;
        volume[root] += glm::dot(a, glm::cross(b, c));
    }
    std::vector<uint8_t> out(count, 0);
    for (uint32_t t = 0; t < count; ++t) {
        const uint32_t root = findRoot(parent, t);
        out[t] = !open[root] && volume[root] > 0.0 ? 1 : 0;
    }
    return out;
}

void splitClosedDraws(Refinement& refinement, const std::vector<glm::vec3>& positions) {
    std::vector<uint32_t> vertices(refinement.surfaceTriangles.size());
    for (size_t i = 0; i < vertices.size(); ++i) vertices[i] = refinement.surfacePoints[refinement.surfaceTriangles[i]].vertex;
    const std::vector<uint8_t> closed = closedOutwardTriangles(vertices, positions);
    std::vector<uint32_t> triangles;
    triangles.reserve(refinement.surfaceTriangles.size());
    std::vector<SurfaceDraw> draws;
    for (const SurfaceDraw& draw : refinement.draws) {
        for (int cull = 1; cull >= 0; --cull) {
            SurfaceDraw part{static_cast<uint32_t>(triangles.size()), 0, draw.texture, cull == 1};
            for (uint32_t i = draw.firstIndex; i < draw.firstIndex + draw.indexCount; i += 3) {
                if (closed[i / 3] != cull) continue;
                triangles.insert(triangles.end(), refinement.surfaceTriangles.begin() + i,
                                 refinement.surfaceTriangles.begin() + i + 3);
            }
            part.indexCount = static_cast<uint32_t>(triangles.size()) - part.firstIndex;
            if (part.indexCount > 0) draws.push_back(part);
        }
    }
    refinement.surfaceTriangles = std::move(triangles);
    refinement.draws = std::move(draws);
}

}  // namespace dao
