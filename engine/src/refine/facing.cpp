// Which surfaces cast from both faces: open sheets, found per connected component by asking
// whether the surface has a far side (see openSheetVertices in dao/geometry.h).
#include <algorithm>
#include <cmath>
#include <memory>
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

// One connected component of a part: its faces (indices into the part's face list), triangles
// (a fan per face) and bounds.
struct Component {
    uint32_t part = 0;
    std::vector<uint32_t> faces;
    std::vector<Triangle> triangles;
    glm::dvec3 lo{INFINITY}, hi{-INFINITY};
};

// The components of every part at the given cage positions, with the component of each cage
// vertex (DAO_NO_VERTEX for a vertex no face uses), and each face's centre and area normal
// (Newell: the sum of the fan's cross products), by global face index.
struct Surface {
    std::vector<Component> components;
    std::vector<uint32_t> componentOfVertex;
    std::vector<glm::dvec3> centres, areaNormals;
};

Surface surfaceOf(const Cage& cage, const std::vector<glm::vec3>& positions) {
    Surface s;
    s.componentOfVertex.assign(cage.vertices.size(), DAO_NO_VERTEX);
    s.centres.resize(cage.faceVertexCounts.size());
    s.areaNormals.resize(cage.faceVertexCounts.size());
    for (uint32_t partIndex = 0; partIndex < cage.parts.size(); ++partIndex) {
        const CagePart& part = cage.parts[partIndex];
        auto position = [&](uint32_t local) { return glm::dvec3(positions[part.firstVertex + local]); };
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
        std::vector<uint32_t> componentOfRoot(part.vertexCount, DAO_NO_VERTEX);
        for (uint32_t f = 0; f < part.faceCount; ++f) {
            const uint32_t n = cage.faceVertexCounts[part.firstFace + f];
            const uint32_t* idx = cage.faceVertexIndices.data() + firstIndex[f];
            const uint32_t root = components.find(idx[0]);
            if (componentOfRoot[root] == DAO_NO_VERTEX) {
                componentOfRoot[root] = uint32_t(s.components.size());
                s.components.emplace_back();
                s.components.back().part = partIndex;
            }
            Component& c = s.components[componentOfRoot[root]];
            const uint32_t face = part.firstFace + f;
            c.faces.push_back(face);
            glm::dvec3 centre(0.0), areaNormal(0.0);
            for (uint32_t k = 0; k < n; ++k) {
                centre += position(idx[k]);
                c.lo = glm::min(c.lo, position(idx[k]));
                c.hi = glm::max(c.hi, position(idx[k]));
            }
            for (uint32_t k = 1; k + 1 < n; ++k) {
                const Triangle t{position(idx[0]), position(idx[k]), position(idx[k + 1]), face};
                areaNormal += 0.5 * glm::cross(t.b - t.a, t.c - t.a);
                c.triangles.push_back(t);
            }
            s.centres[face] = centre / double(n);
            s.areaNormals[face] = areaNormal;
        }
        for (uint32_t v = 0; v < part.vertexCount; ++v)
            s.componentOfVertex[part.firstVertex + v] = componentOfRoot[components.find(v)];
    }
    return s;
}

// The area-weighted share of sampled faces whose ray along -normal, from the face's centre, meets
// another face of the same component.
double farSideShare(const Surface& s, const Component& c) {
    const double size = glm::length(c.hi - c.lo);
    const double eps = 1e-6 * size;
    const size_t samples = std::min<size_t>(c.faces.size(), kFacingSamples);
    double hit = 0.0, total = 0.0;
    for (size_t k = 0; k < samples; ++k) {
        const uint32_t face = c.faces[(2 * k + 1) * c.faces.size() / (2 * samples)];
        const double area = glm::length(s.areaNormals[face]);
        if (!(area > 0.0)) continue;
        const glm::dvec3 dir = -s.areaNormals[face] / area;
        const glm::dvec3 origin = s.centres[face] + eps * dir;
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

std::vector<uint8_t> componentSheets(const Surface& s) {
    std::vector<uint8_t> sheet(s.components.size());
    for (size_t i = 0; i < s.components.size(); ++i) sheet[i] = farSideShare(s, s.components[i]) < 0.5 ? 1 : 0;
    return sheet;
}

// The signed solid angle of triangle t seen from p (Van Oosterom and Strackee 1983).
double solidAngle(const Triangle& t, const glm::dvec3& p) {
    const glm::dvec3 a = t.a - p, b = t.b - p, d = t.c - p;
    const double la = glm::length(a), lb = glm::length(b), ld = glm::length(d);
    const double numerator = glm::dot(a, glm::cross(b, d));
    const double denominator = la * lb * ld + glm::dot(a, b) * ld + glm::dot(a, d) * lb + glm::dot(b, d) * la;
    return 2.0 * std::atan2(numerator, denominator);
}

// The generalised winding number of a component's triangles (Jacobson et al. 2013): the sum of
// their signed solid angles over 4 pi. About +-1 inside a closed surface, 0 outside, and in
// between near the holes of an open one. Evaluated as Barill et al. (2018) do: a binary tree over
// the triangles, where a node far enough from p (distance > kFarFactor * its radius) counts as its
// area vector seen from its area-weighted centre (the dipole term), and nearer nodes open.
class WindingTree {
public:
    explicit WindingTree(std::vector<Triangle> triangles) : triangles_(std::move(triangles)) {
        if (triangles_.empty()) return;
        nodes_.resize(1);
        build(0, 0, uint32_t(triangles_.size()));
    }

    double at(const glm::dvec3& p) const {
        if (nodes_.empty()) return 0.0;
        double sum = 0.0;
        uint32_t stack[64];
        uint32_t depth = 0;
        stack[depth++] = 0;
        while (depth > 0) {
            const Node& n = nodes_[stack[--depth]];
            const glm::dvec3 d = n.centre - p;
            const double distance = glm::length(d);
            if (distance > kFarFactor * n.radius) {
                sum += glm::dot(d, n.areaVector) / (distance * distance * distance);
            } else if (n.left == 0 || depth + 2 > 64) {
                for (uint32_t i = n.first; i < n.first + n.count; ++i) sum += solidAngle(triangles_[i], p);
            } else {
                stack[depth++] = n.left;
                stack[depth++] = n.left + 1;
            }
        }
        return sum / (4.0 * 3.14159265358979323846);
    }

private:
    static constexpr double kFarFactor = 1.5;
    static constexpr uint32_t kLeafSize = 8;
    struct Node {
        glm::dvec3 centre{0.0}, areaVector{0.0};
        double radius = 0.0;
        uint32_t first = 0, count = 0, left = 0;  // children left, left + 1 (0: a leaf)
    };

    static glm::dvec3 middle(const Triangle& t) { return (t.a + t.b + t.c) / 3.0; }

    // Builds the node for triangles [first, first + count) into nodes_[slot]; an inner node's two
    // children take two adjacent new slots.
    void build(uint32_t slot, uint32_t first, uint32_t count) {
        Node n;
        n.first = first;
        n.count = count;
        double area = 0.0;
        glm::dvec3 weighted(0.0), lo(INFINITY), hi(-INFINITY);
        for (uint32_t i = first; i < first + count; ++i) {
            const Triangle& t = triangles_[i];
            const glm::dvec3 vector = 0.5 * glm::cross(t.b - t.a, t.c - t.a);
            const double a = glm::length(vector);
            n.areaVector += vector;
            area += a;
            weighted += a * middle(t);
            lo = glm::min(lo, middle(t));
            hi = glm::max(hi, middle(t));
        }
        n.centre = area > 0.0 ? weighted / area : 0.5 * (lo + hi);
        for (uint32_t i = first; i < first + count; ++i) {
            const Triangle& t = triangles_[i];
            n.radius = std::max({n.radius, glm::length(t.a - n.centre), glm::length(t.b - n.centre),
                                 glm::length(t.c - n.centre)});
        }
        if (count > kLeafSize) {  // split at the median centre along the longest extent
            const glm::dvec3 extent = hi - lo;
            const int axis = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
            const uint32_t half = count / 2;
            std::nth_element(triangles_.begin() + first, triangles_.begin() + first + half,
                             triangles_.begin() + first + count,
                             [axis](const Triangle& x, const Triangle& y) { return middle(x)[axis] < middle(y)[axis]; });
            n.left = uint32_t(nodes_.size());
            nodes_.resize(nodes_.size() + 2);
            build(n.left, first, half);
            build(n.left + 1, first + half, count - half);
        }
        nodes_[slot] = n;
    }

    std::vector<Triangle> triangles_;
    std::vector<Node> nodes_;
};

std::vector<glm::vec3> restPositions(const Cage& cage) {
    std::vector<glm::vec3> p(cage.vertices.size());
    for (size_t v = 0; v < p.size(); ++v) p[v] = glm::vec3(cage.vertices[v].restPosition);
    // A mirrored part's faces are wound for its mirror image (buildCage): reflect its mesh-space
    // positions too, so that its faces wind outwards here as they do in the world.
    for (const CagePart& part : cage.parts)
        if (part.mirrored)
            for (uint32_t v = part.firstVertex; v < part.firstVertex + part.vertexCount; ++v) p[v].x = -p[v].x;
    return p;
}

}  // namespace

std::vector<uint8_t> openSheetVertices(const Cage& cage) {
    const Surface s = surfaceOf(cage, restPositions(cage));
    const std::vector<uint8_t> sheet = componentSheets(s);
    std::vector<uint8_t> out(cage.vertices.size(), 0);
    for (size_t v = 0; v < out.size(); ++v)
        if (s.componentOfVertex[v] != DAO_NO_VERTEX) out[v] = sheet[s.componentOfVertex[v]];
    return out;
}

std::vector<uint8_t> buriedVertices(const Cage& cage, const Refinement& refinement,
                                    const std::vector<glm::vec3>& cagePositions, const std::vector<uint8_t>& candidates) {
    const Surface s = surfaceOf(cage, cagePositions);
    // The components' classification, from the refinement's (a refined vertex has its component's).
    std::vector<uint8_t> sheet(s.components.size(), 0);
    for (uint32_t v = 0; v < refinement.vertexCount() && v < refinement.openSheet.size(); ++v) {
        const shader::StencilRange range = refinement.stencilRanges[v];
        if (range.count == 0) continue;
        const uint32_t c = s.componentOfVertex[refinement.stencilSources[range.begin]];
        if (c != DAO_NO_VERTEX) sheet[c] = refinement.openSheet[v];
    }
    // The cage vertices to test: the stencil sources of the candidates (all when none are given).
    std::vector<uint8_t> asked(cage.vertices.size(), candidates.empty() ? 1 : 0);
    for (uint32_t v = 0; v < candidates.size() && v < refinement.vertexCount(); ++v)
        if (candidates[v]) {
            const shader::StencilRange range = refinement.stencilRanges[v];
            for (uint32_t k = range.begin; k < range.begin + range.count; ++k) asked[refinement.stencilSources[k]] = 1;
        }
    // Component by component, the asked cage vertices inside its bounds, found in them sorted by x.
    std::vector<uint32_t> byX;
    for (uint32_t v = 0; v < cage.vertices.size(); ++v)
        if (asked[v] && s.componentOfVertex[v] != DAO_NO_VERTEX) byX.push_back(v);
    std::sort(byX.begin(), byX.end(), [&](uint32_t a, uint32_t b) { return cagePositions[a].x < cagePositions[b].x; });
    std::vector<uint8_t> cageBuried(cage.vertices.size(), 0);
    for (uint32_t c = 0; c < s.components.size(); ++c) {
        const Component& body = s.components[c];
        if (sheet[c]) continue;
        auto begin = std::lower_bound(byX.begin(), byX.end(), body.lo.x,
                                      [&](uint32_t v, double x) { return cagePositions[v].x < x; });
        std::unique_ptr<WindingTree> tree;  // built when first asked
        for (auto it = begin; it != byX.end() && cagePositions[*it].x <= body.hi.x; ++it) {
            const uint32_t v = *it;
            const glm::dvec3 p(cagePositions[v]);
            if (cageBuried[v] || s.componentOfVertex[v] == c || glm::any(glm::lessThan(p, body.lo)) ||
                glm::any(glm::greaterThan(p, body.hi)))
                continue;
            if (!tree) tree = std::make_unique<WindingTree>(body.triangles);
            if (std::abs(tree->at(p)) > 0.5) cageBuried[v] = 1;
        }
    }
    // A refined vertex is buried when every cage vertex it is made of is.
    std::vector<uint8_t> buried(refinement.vertexCount(), 0);
    for (uint32_t v = 0; v < refinement.vertexCount(); ++v) {
        const shader::StencilRange range = refinement.stencilRanges[v];
        if (range.count == 0 || (!candidates.empty() && !candidates[v])) continue;
        bool all = true;
        for (uint32_t k = range.begin; k < range.begin + range.count && all; ++k)
            all = refinement.stencilWeights[k] == 0.0f || cageBuried[refinement.stencilSources[k]];
        buried[v] = all ? 1 : 0;
    }
    return buried;
}

}  // namespace dao
