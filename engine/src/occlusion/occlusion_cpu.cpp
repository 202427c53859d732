// CPU reference of the occlusion pipeline: disks, refit and the two passes, with the same math
// (emitterShadow in shaders/shared.h) and the same walk as the compute shaders.
#include <algorithm>
#include <stdexcept>
#include <string>

#include "dao/error.h"
#include "dao/occlusion.h"

namespace dao {

namespace {

// The walk's list of near-field leaves: blocks of 32 node indices with a mask each, in the order
// met, at most DAO_NEAR_BLOCKS (the same list as in shaders/occlusion.comp).
// Each block also holds the subtree weight (smooth level of detail) of its leaves.
struct NearLeaves {
    uint32_t blocks[DAO_NEAR_BLOCKS], masks[DAO_NEAR_BLOCKS];
    float scales[DAO_NEAR_BLOCKS];
    uint32_t count = 0, open = 0, openMask = 0;
    float openScale = 1.0f;

    bool add(uint32_t node, float scale) {  // false: the list is full, the leaf casts through its disk
        const uint32_t block = node >> 5, bit = 1u << (node & 31);
        if (openMask != 0 && block == open && scale == openScale) {
            openMask |= bit;
            return true;
        }
        if (openMask != 0) {
            if (count + 1 >= DAO_NEAR_BLOCKS) return false;
            blocks[count] = open;
            scales[count] = openScale;
            masks[count++] = openMask;
        }
        open = block;
        openMask = bit;
        openScale = scale;
        return true;
    }
    void close() {
        if (openMask == 0) return;
        blocks[count] = open;
        scales[count] = openScale;
        masks[count++] = openMask;
        openMask = 0;
    }
};

// The walk's partial cluster blends, innermost first (the same DAO_BLEND_DEPTH slots as the
// shader): where each blended subtree ends (DAO_NO_NODE: free) and the weight to restore there.
struct Blends {
    uint32_t end[DAO_BLEND_DEPTH] = {DAO_NO_NODE, DAO_NO_NODE, DAO_NO_NODE, DAO_NO_NODE};
    float restore[DAO_BLEND_DEPTH] = {1.0f, 1.0f, 1.0f, 1.0f};
    float scale = 1.0f;  // weight of the subtree the walk is in

    bool full() const { return end[DAO_BLEND_DEPTH - 1] != DAO_NO_NODE; }
    void enter(uint32_t next, float w) {
        if (next != end[0]) {  // a subtree ending with the innermost one shares its slot
            for (uint32_t i = DAO_BLEND_DEPTH - 1; i > 0; --i) {
                end[i] = end[i - 1];
                restore[i] = restore[i - 1];
            }
            end[0] = next;
            restore[0] = scale;
        }
        scale *= 1.0f - w;
    }
    void leave(uint32_t node) {  // at most one subtree ends at `node`
        if (end[0] != node) return;
        scale = restore[0];
        for (uint32_t i = 0; i + 1 < DAO_BLEND_DEPTH; ++i) {
            end[i] = end[i + 1];
            restore[i] = restore[i + 1];
        }
        end[DAO_BLEND_DEPTH - 1] = DAO_NO_NODE;
    }
};

}  // namespace

bool operator==(const OcclusionSettings& a, const OcclusionSettings& b) {
    // A frame that keeps the last occlusion compares every setting (FrameInputs::reuseOcclusion).
    // The binding names every field and stops compiling when one is added: add it below too.
    [[maybe_unused]] const auto& [method, directions, depthMapResolution, kernel, facing, threshold, horizonScale,
                                  edgeScale, darkThreshold, darkFrom, darkTo, clusterNormals, passes, blend, brute, nearField, lodBand, directional, coverage, cellFootprint, horizonCull, walk, coarseReceivers,
                                  coarseTolerance, iterationLimit, indirect] = a;
    return a.method == b.method && a.directions == b.directions && a.depthMapResolution == b.depthMapResolution &&
           a.kernel == b.kernel && a.facing == b.facing && a.threshold == b.threshold &&
           a.horizonScale == b.horizonScale && a.edgeScale == b.edgeScale && a.darkThreshold == b.darkThreshold &&
           a.darkFrom == b.darkFrom && a.darkTo == b.darkTo && a.clusterNormals == b.clusterNormals && a.passes == b.passes &&
           a.blend == b.blend && a.brute == b.brute && a.nearField == b.nearField && a.lodBand == b.lodBand &&
           a.directional == b.directional && a.coverage == b.coverage && a.cellFootprint == b.cellFootprint && a.horizonCull == b.horizonCull && a.walk == b.walk &&
           a.coarseReceivers == b.coarseReceivers &&
           a.coarseTolerance == b.coarseTolerance && a.iterationLimit == b.iterationLimit && a.indirect == b.indirect;
}

bool usesCoverageCells(const OcclusionSettings& s, bool layered) {
    return s.directional && (s.coverage == Coverage::Cells || (s.coverage == Coverage::Auto && layered));
}

float cellFootprintFor(const OcclusionSettings& s, bool layered) {
    if (!usesCoverageCells(s, layered)) return 0.0f;
    return s.cellFootprint != kCellFootprintAuto ? s.cellFootprint : layered ? 0.0f : 0.25f;
}

const char* coverageName(const OcclusionSettings& s, bool layered) {
    return !s.directional ? "sum" : usesCoverageCells(s, layered) ? "cells" : "bins";
}

bool coarseReceiversFor(Receivers receivers, const Refinement& r) {
    if (receivers != Receivers::Auto) return receivers == Receivers::Coarse;
    return r.level >= 2 || (r.level == 1 && r.vertexCount() >= kCoarseReceiversFrom);
}

float carryTolerance(const OcclusionSettings& s, int level, size_t receivers) {
    if (s.coarseTolerance != kCoarseToleranceAuto) return s.coarseTolerance;
    return level >= 2 && receivers >= kDenseReceiversFrom ? 0.3f : 0.15f;
}

std::vector<shader::Disk> computeDisks(const Refinement& r, const std::vector<glm::vec3>& positions) {
    std::vector<shader::Disk> disks(r.vertexCount());
    for (uint32_t v = 0; v < r.vertexCount(); ++v) {
        glm::vec3 normalSum(0.0f);
        float area = 0.0f, reach = 0.0f;
        const shader::AdjacencyRange a = r.adjacencyRanges[v];
        for (uint32_t k = a.begin; k < a.begin + a.count; ++k) {
            const glm::uvec4 f = r.faces[r.adjacentFaces[k]];
            const glm::vec3 p0 = positions[f.x], p1 = positions[f.y], p2 = positions[f.z];
            const bool triangle = f.w == DAO_NO_VERTEX;
            const glm::vec3 n2 = triangle ? glm::cross(p1 - p0, p2 - p0) : glm::cross(p2 - p0, positions[f.w] - p1);
            normalSum += n2;
            area += 0.5f * glm::length(n2) / (triangle ? 3.0f : 4.0f);
        }
        const shader::AdjacencyRange owned = r.ownedRanges[v];
        for (uint32_t k = owned.begin; k < owned.begin + owned.count; ++k) {
            const glm::uvec4 q = r.ownedPolygons[k];
            const uint32_t w = shader::nearCorner(q, 3);
            reach = shader::polygonReach(reach, positions[v], positions[q.x], positions[q.y], positions[q.z],
                                         w == DAO_NO_VERTEX ? positions[v] : positions[w]);
        }
        const float len = glm::length(normalSum);
        disks[v].positionArea = glm::vec4(positions[v], area);
        disks[v].normal = glm::vec4(len > 0.0f ? normalSum / len : glm::vec3(0, 0, 1), reach);
    }
    return disks;
}

void refitGeometry(Hierarchy& h, const std::vector<shader::Disk>& disks) {
    for (uint32_t i = 0; i < h.levels[0].count; ++i) {
        shader::DiskNode& leaf = h.nodes[h.levels[0].first + i];
        const shader::Disk& d = disks[shader::nodeVertex(leaf.links)];
        leaf.positionArea = glm::vec4(glm::vec3(d.positionArea), shader::nodeIsBuried(leaf.links) ? 0.0f : d.positionArea.w);
        leaf.normalRadius = d.normal;  // the disk's normal and reach
        shader::setNormalMoments(leaf, shader::leafNormalMoments(glm::vec3(d.normal)));
    }
    for (size_t l = 1; l < h.levels.size(); ++l)
        for (uint32_t i = 0; i < h.levels[l].count; ++i) {
            shader::DiskNode& node = h.nodes[h.levels[l].first + i];
            glm::vec3 p(0.0f);
            shader::NormalMoments sum = shader::leafNormalMoments(glm::vec3(0.0f));
            float area = 0.0f;
            for (uint32_t c = shader::nodeFirstChild(node.links); c < shader::nodeFirstChild(node.links) + shader::nodeChildCount(node.links); ++c) {
                const shader::DiskNode& child = h.nodes[c];
                const float a = child.positionArea.w;
                area += a;
                p += a * glm::vec3(child.positionArea);
                shader::addNormalMoments(sum, shader::normalMoments(child), a);
            }
            const shader::DiskNode& first = h.nodes[shader::nodeFirstChild(node.links)];
            node.positionArea = glm::vec4(area > 0.0f ? p / area : glm::vec3(first.positionArea), area);
            float radius = 0.0f;
            for (uint32_t c = shader::nodeFirstChild(node.links); c < shader::nodeFirstChild(node.links) + shader::nodeChildCount(node.links); ++c)
                radius = shader::boundsRadius(radius, glm::vec3(node.positionArea), glm::vec3(h.nodes[c].positionArea), h.nodes[c].normalRadius.w);
            // No area (every leaf buried): the first child's normal and moments stand in.
            const shader::NormalMoments m = area > 0.0f ? shader::finishNormalMoments(sum, area) : shader::normalMoments(first);
            const float len = glm::length(m.mean);
            node.normalRadius = glm::vec4(len > 0.0f ? m.mean / len : glm::vec3(first.normalRadius), radius);
            shader::setNormalMoments(node, m);
        }
}

void refitAccessibility(Hierarchy& h, const std::vector<shader::Occlusion>& pass1) {
    for (uint32_t i = 0; i < h.levels[0].count; ++i) {
        shader::DiskNode& leaf = h.nodes[h.levels[0].first + i];
        leaf.accessibility.x = pass1[shader::nodeVertex(leaf.links)].bentAccessibility.w;
    }
    for (size_t l = 1; l < h.levels.size(); ++l)
        for (uint32_t i = 0; i < h.levels[l].count; ++i) {
            shader::DiskNode& node = h.nodes[h.levels[l].first + i];
            float area = 0.0f, weighted = 0.0f;
            for (uint32_t c = shader::nodeFirstChild(node.links); c < shader::nodeFirstChild(node.links) + shader::nodeChildCount(node.links); ++c) {
                area += h.nodes[c].positionArea.w;
                weighted += h.nodes[c].positionArea.w * h.nodes[c].accessibility.x;
            }
            node.accessibility.x = area > 0.0f ? weighted / area : h.nodes[shader::nodeFirstChild(node.links)].accessibility.x;
        }
}

namespace {

// The receivers among `vertexCount` disks (a test may pass disks without a refinement).
std::vector<uint32_t> receiverList(const Refinement& r, const OcclusionSettings& s, size_t vertexCount) {
    if (s.coarseReceivers) return r.carry.receivers;
    std::vector<uint32_t> all(vertexCount);
    for (uint32_t v = 0; v < vertexCount; ++v) all[v] = v;
    return all;
}

}  // namespace

std::vector<uint32_t> receiversOf(const Refinement& r, const OcclusionSettings& s) {
    return receiverList(r, s, r.vertexCount());
}

namespace {

// One pass for the given receivers; the other results stay zero. With `radiance` (per node, the
// gather pass DAO_PASS_GATHER): also each receiver's gathered light into `gathered`.
std::vector<shader::Occlusion> occlusionPassAt(const Hierarchy& h, const Refinement& r,
                                               const std::vector<shader::Disk>& disks, const OcclusionSettings& s,
                                               int pass, const std::vector<uint32_t>& receivers,
                                               std::vector<uint32_t>* evaluations, const std::vector<float>* darkness,
                                               const std::vector<glm::vec4>* radiance = nullptr,
                                               std::vector<glm::vec4>* gathered = nullptr) {
    const bool perReceiver = s.darkThreshold > 0.0f && !s.brute;
    if (perReceiver && (!darkness || darkness->size() != disks.size()))
        throw std::invalid_argument("occlusionPass: darkThreshold needs the darkness of every refined vertex (" +
                                    std::to_string(disks.size()) + "), as Renderer::darkness reads it");
    std::vector<shader::Occlusion> out(disks.size(), shader::Occlusion{glm::vec4(0.0f)});
    if (gathered) gathered->assign(disks.size(), glm::vec4(0.0f));
    if (evaluations) evaluations->assign(receivers.size(), 0);
    const uint32_t kernel = static_cast<uint32_t>(s.kernel), facing = static_cast<uint32_t>(s.facing);
    const bool cells = usesCoverageCells(s, h.layered());
    const float footprint = cellFootprintFor(s, h.layered());
    for (size_t ri = 0; ri < receivers.size(); ++ri) {
        const uint32_t v = receivers[ri];
        const glm::vec3 p(disks[v].positionArea), n(disks[v].normal);
        float shadow = 0.0f;
        glm::vec3 bent = n;
        uint32_t count = 0;
        const uint32_t receiver = v;
        const float threshold = shader::receiverThreshold(s.threshold, s.darkThreshold, perReceiver ? (*darkness)[v] : 0.0f,
                                                          s.darkFrom, s.darkTo);
        const glm::vec3 frameT = shader::frameTangent(n, glm::vec3(disks[frameNeighborOf(r, v)].positionArea) - p);
        const glm::vec3 frameB = glm::cross(n, frameT);
        // DAO_BINS: bin b is component b % 4 of vector b / 4 in the first four; or the DAO_CELL_VECTORS
        // coverage cells
        glm::vec4 farBins[DAO_CELL_VECTORS] = {}, nearBins[DAO_CELL_VECTORS] = {};
        glm::vec3 light(0.0f), lightSum(0.0f);  // the gather: the emitter's light, the shadow-weighted sum
        float rawShadow = 0.0f;
        auto addShadow = [&](glm::vec3 dir, float amount, bool near) {
            bent -= amount * dir;
            if (radiance) {
                lightSum += amount * light;
                rawShadow += amount;
            }
            if (!s.directional) {
                shadow += amount;
                return;
            }
            glm::vec4* bins = near ? nearBins : farBins;
            if (cells) {  // the footprint's row shares times its column shares
                const float w = shader::cellFootprint(amount, footprint);
                glm::vec4 x[2], y[2];
                shader::cellShares(glm::dot(dir, frameT), w, x[0], x[1]);
                shader::cellShares(glm::dot(dir, frameB), w, y[0], y[1]);
                for (uint32_t j = 0; j < DAO_CELL_ROWS; ++j)
                    for (uint32_t half = 0; half < 2; ++half) bins[2 * j + half] += (amount * y[j / 4][j % 4]) * x[half];
                return;
            }
            glm::vec4 shares[4];
            shader::binShares(frameT, frameB, n, dir, amount, shares[0], shares[1], shares[2], shares[3]);
            for (int k = 0; k < 4; ++k) bins[k] += shares[k];
        };
        auto lightOf = [&](const shader::DiskNode& e) {
            return radiance ? glm::vec3((*radiance)[size_t(&e - h.nodes.data())]) : glm::vec3(0.0f);
        };
        auto faceShadow = [&](const shader::DiskNode& e, float scale) {  // the near field: the polygons a leaf's vertex owns
            light = lightOf(e);
            const float weight = scale * shader::passWeight(uint32_t(pass), e);
            const uint32_t f = shader::emitterFacing(facing, e.links);
            const shader::AdjacencyRange range = r.ownedRanges[shader::nodeVertex(e.links)];
            for (uint32_t k = range.begin; k < range.begin + range.count; ++k) {
                const glm::uvec4 face = shader::castPolygon(r.ownedPolygons[k], receiver);
                if (face.x == DAO_NO_VERTEX) continue;
                uint32_t corners = face.w == DAO_NO_VERTEX ? 3u : 4u;
                glm::vec3 q[4];
                for (uint32_t c = 0; c < 4; ++c) q[c] = glm::vec3(disks[face[c < corners ? c : 2]].positionArea);
                uint32_t polygonFacing = f;
                if (corners == 4 && shader::isJoinedQuad(r.ownedPolygons[k]))
                    corners = shader::joinedQuadCorners(p, q[0], q[1], q[2], q[3], polygonFacing);
                if (corners == 0) continue;
                const glm::vec4 sv = shader::polygonShadow(p, n, q, corners, polygonFacing);
                if (sv.w > 0.0f) addShadow(glm::vec3(sv), weight * sv.w, true);
            }
        };
        auto diskShadow = [&](const shader::DiskNode& e, float scale) {
            light = lightOf(e);
            const glm::vec4 sv = shader::nodeShadow(p, n, e, kernel, facing, uint32_t(s.clusterNormals), shader::normalMoments(e));
            if (sv.w > 0.0f) addShadow(glm::vec3(sv), scale * shader::passWeight(uint32_t(pass), e) * sv.w, false);
        };
        // The weight of a leaf's disk against its faces (1: the disk alone).
        auto diskShare = [&](const shader::DiskNode& e, float d2) {
            return shader::diskShare(d2, e.positionArea.w, s.nearField, s.lodBand);
        };
        if (s.brute) {
            for (uint32_t i = 0; i < h.levels[0].count; ++i) {
                const shader::DiskNode& e = h.nodes[h.levels[0].first + i];
                const glm::vec3 d = glm::vec3(e.positionArea) - p;
                ++count;
                const float share = diskShare(e, glm::dot(d, d));
                if (share < 1.0f) faceShadow(e, 1.0f - share);
                if (share > 0.0f) diskShadow(e, share);
            }
        } else {
            // The walk lists the near-field leaves (DAO_NEAR_BLOCKS in shaders/shared.h) and casts
            // their faces after it, block by block, as the shader does; leaves past the list cast
            // through their disks. A cluster in its blend band counts at weight w and its subtree
            // at 1 - w.
            NearLeaves near;
            Blends blends;
            uint32_t node = h.root;
            while (node != DAO_NO_NODE) {
                blends.leave(node);
                const shader::DiskNode& e = h.nodes[node];
                const glm::vec3 d = glm::vec3(e.positionArea) - p;
                const float d2 = glm::dot(d, d);
                const bool leaf = shader::nodeIsLeaf(e.links);
                const bool below = shader::nodeBelowHorizon(n, d, e, s.horizonCull ? 1u : 0u);
                const float limit = shader::clusterLimit(e, n, d, d2, threshold, s.horizonScale, s.edgeScale, uint32_t(s.clusterNormals), shader::normalMoments(e));
                const float w = below ? 1.0f : shader::nodeWeight(e, d2, limit, s.lodBand, blends.full());
                if (w > 0.0f && !below) {
                    ++count;
                    float share = w;
                    if (leaf) {
                        const float disk = diskShare(e, d2);
                        if (disk < 1.0f && near.add(node, blends.scale)) share = disk;
                    }
                    if (share > 0.0f) diskShadow(e, blends.scale * share);
                }
                if (w < 1.0f) {
                    if (w > 0.0f) blends.enter(shader::nodeNext(e.links), w);
                    node = shader::nodeFirstChild(e.links);
                } else {
                    node = shader::nodeNext(e.links);
                }
            }
            near.close();
            for (uint32_t i = 0; i < near.count; ++i)
                for (uint32_t bits = near.masks[i]; bits != 0; bits &= bits - 1) {
                    const shader::DiskNode& e = h.nodes[(near.blocks[i] << 5) + uint32_t(__builtin_ctz(bits))];
                    const glm::vec3 d = glm::vec3(e.positionArea) - p;
                    faceShadow(e, near.scales[i] * (1.0f - diskShare(e, glm::dot(d, d))));
                }
        }
        if (cells)
            for (uint32_t k = 0; k < DAO_CELL_VECTORS; ++k)
                shader::addResolvedCells(shadow, nearBins[k], farBins[k], shader::cellMeasures(k));
        else if (s.directional)
            for (int k = 0; k < 4; ++k) shader::addResolvedBins(shadow, nearBins[k], farBins[k]);
        const float len = glm::length(bent);
        out[v].bentAccessibility = glm::vec4(len > 0.0f ? bent / len : n, 1.0f - std::clamp(shadow, 0.0f, 1.0f));
        if (gathered)
            (*gathered)[v] = glm::vec4(rawShadow > 0.0f ? lightSum * (std::clamp(shadow, 0.0f, 1.0f) / rawShadow) : glm::vec3(0.0f), 0.0f);
        if (evaluations) (*evaluations)[ri] = count;
    }
    return out;
}

// Coarse receivers: carry `result` to every vertex, then compute the refined vertices directly
// (their pass-2 value blended with their own pass 1, as at every receiver).
void carryAndRefine(const Hierarchy& h, const Refinement& r, const std::vector<shader::Disk>& disks,
                    const OcclusionSettings& s, int pass, const std::vector<RefinedVertex>& refined,
                    const std::vector<shader::Occlusion>& pass1, std::vector<shader::Occlusion>& result,
                    const std::vector<float>* darkness) {
    carryToRefined(r.carry, result);
    std::vector<uint32_t> vertices;
    for (const RefinedVertex& rv : refined) vertices.push_back(rv.vertex);
    const std::vector<shader::Occlusion> direct = occlusionPassAt(h, r, disks, s, pass, vertices, nullptr, darkness);
    for (const RefinedVertex& rv : refined) {
        glm::vec4 own = direct[rv.vertex].bentAccessibility;
        if (pass == 2) own.w = blendAccessibility(pass1[rv.vertex].bentAccessibility.w, own.w, s);
        result[rv.vertex].bentAccessibility = shader::mixRefined(result[rv.vertex].bentAccessibility, own, rv.weight);
    }
}

}  // namespace

std::vector<shader::Occlusion> occlusionPass(const Hierarchy& h, const Refinement& r,
                                             const std::vector<shader::Disk>& disks, const OcclusionSettings& s,
                                             int pass, std::vector<uint32_t>* evaluations,
                                             const std::vector<float>* darkness) {
    return occlusionPassAt(h, r, disks, s, pass, receiverList(r, s, disks.size()), evaluations, darkness);
}

std::vector<shader::Occlusion> occlusionPassFor(const Hierarchy& h, const Refinement& r,
                                                const std::vector<shader::Disk>& disks, const OcclusionSettings& s,
                                                int pass, const std::vector<uint32_t>& receivers,
                                                std::vector<uint32_t>* evaluations, const std::vector<float>* darkness) {
    for (uint32_t v : receivers)
        if (v >= disks.size()) throw std::invalid_argument("occlusionPassFor: receiver " + std::to_string(v) + " is not a refined vertex");
    return occlusionPassAt(h, r, disks, s, pass, receivers, evaluations, darkness);
}

std::vector<shader::Occlusion> computeOcclusion(Hierarchy& h, const Refinement& r,
                                                const std::vector<shader::Disk>& disks, const OcclusionSettings& s,
                                                std::vector<shader::Occlusion>* pass1Out, const std::vector<float>* darkness) {
    refitGeometry(h, disks);
    std::vector<shader::Occlusion> pass1 = occlusionPass(h, r, disks, s, 1, nullptr, darkness);
    std::vector<RefinedVertex> refined;
    if (s.coarseReceivers) {
        refined = refineByTolerance(r.carry, pass1, carryTolerance(s, r.level, r.carry.receivers.size()));  // (reads the receivers only)
        const std::vector<shader::Occlusion> none;
        carryAndRefine(h, r, disks, s, 1, refined, none, pass1, darkness);
    }
    std::vector<shader::Occlusion> result = pass1;
    if (s.passes == 2) {
        refitAccessibility(h, pass1);
        result = occlusionPass(h, r, disks, s, 2, nullptr, darkness);
        for (uint32_t v : receiverList(r, s, disks.size()))
            result[v].bentAccessibility.w =
                blendAccessibility(pass1[v].bentAccessibility.w, result[v].bentAccessibility.w, s);
        if (s.coarseReceivers) carryAndRefine(h, r, disks, s, 2, refined, pass1, result, darkness);
    }
    if (pass1Out) *pass1Out = std::move(pass1);
    return result;
}

OcclusionSettings darknessSettings(bool coarseReceivers) {
    OcclusionSettings s;
    s.passes = 1;
    s.darkThreshold = 0.0f;
    s.coverage = Coverage::Auto;
    s.cellFootprint = 0.0f;
    s.coarseReceivers = coarseReceivers;
    s.coarseTolerance = 10.0f;
    s.threshold = 4.0f;
    s.nearField = 0.0f;
    return s;
}

std::vector<float> computeDarkness(Hierarchy& h, const Refinement& r, const std::vector<std::vector<glm::vec3>>& posedCages) {
    if (posedCages.empty()) throw std::invalid_argument("computeDarkness: no poses");
    const OcclusionSettings s = darknessSettings(!r.carry.receivers.empty());
    std::vector<float> largest(r.vertexCount(), 0.0f);
    for (const std::vector<glm::vec3>& cage : posedCages) {
        const std::vector<shader::Disk> disks = computeDisks(r, applyStencils(r, cage));
        const std::vector<shader::Occlusion> pass1 = computeOcclusion(h, r, disks, s);
        for (size_t v = 0; v < largest.size(); ++v) largest[v] = std::max(largest[v], 1.0f - pass1[v].bentAccessibility.w);
    }
    return largest;
}

std::vector<glm::vec4> computeIndirect(const Hierarchy& h, const Refinement& r, const std::vector<shader::Disk>& disks,
                                       const std::vector<shader::Occlusion>& final, const std::vector<glm::vec4>& albedo,
                                       const OcclusionSettings& settings, const std::vector<shader::Occlusion>* pass1) {
    OcclusionSettings s = settings;  // the gather: over the hierarchy, form factors, light from front faces
    s.kernel = Kernel::FormFactor;
    s.facing = Facing::Front;
    s.brute = false;
    s.darkThreshold = 0.0f;  // (tau everywhere)
    s.coarseReceivers = s.coarseReceivers && s.method == Method::Disks;  // depth maps made no refine list
    if (s.coarseReceivers && !pass1) throw std::logic_error("computeIndirect: coarse receivers need pass 1");
    const std::vector<uint32_t> receivers = receiverList(r, s, disks.size());
    const std::vector<RefinedVertex> refined =
        s.coarseReceivers ? refineByTolerance(r.carry, *pass1, carryTolerance(s, r.level, r.carry.receivers.size())) : std::vector<RefinedVertex>{};
    std::vector<uint32_t> refinedVertices;
    for (const RefinedVertex& rv : refined) refinedVertices.push_back(rv.vertex);
    std::vector<glm::vec4> radiance(h.nodes.size(), glm::vec4(0.0f)), indirect(disks.size(), glm::vec4(0.0f));
    for (uint32_t bounce = 1; bounce <= settings.indirect; ++bounce) {
        // Refit mode 2: the leaves' reflected light, then area-weighted means level by level.
        for (uint32_t i = 0; i < h.levels[0].count; ++i) {
            const uint32_t node = h.levels[0].first + i, v = shader::nodeVertex(h.nodes[node].links);
            const glm::vec4 o = final[v].bentAccessibility;
            const glm::vec3 previous = bounce > 1 ? glm::vec3(indirect[v]) : glm::vec3(0.0f);
            radiance[node] = glm::vec4(shader::reflectedLight(glm::vec3(albedo[v]), o.w, o.y,
                                                              glm::dot(glm::vec3(disks[v].normal), shader::keyLightDirection()),
                                                              previous),
                                       0.0f);
        }
        for (size_t l = 1; l < h.levels.size(); ++l)
            for (uint32_t i = 0; i < h.levels[l].count; ++i) {
                const uint32_t node = h.levels[l].first + i;
                const glm::uvec4 links = h.nodes[node].links;
                glm::vec3 sum(0.0f);
                float area = 0.0f;
                for (uint32_t c = shader::nodeFirstChild(links); c < shader::nodeFirstChild(links) + shader::nodeChildCount(links); ++c) {
                    area += h.nodes[c].positionArea.w;
                    sum += h.nodes[c].positionArea.w * glm::vec3(radiance[c]);
                }
                radiance[node] = glm::vec4(area > 0.0f ? sum / area : glm::vec3(radiance[shader::nodeFirstChild(links)]), 0.0f);
            }
        occlusionPassAt(h, r, disks, s, int(DAO_PASS_GATHER), receivers, nullptr, nullptr, &radiance, &indirect);
        if (!s.coarseReceivers) continue;
        // The carry (plain weighted sums), then the vertices pass 1's carry listed, mixed in.
        for (size_t i = 0; i < r.carry.carried.size(); ++i) {
            glm::vec4 sum(0.0f);
            const shader::StencilRange range = r.carry.ranges[i];
            for (uint32_t k = range.begin; k < range.begin + range.count; ++k)
                sum += r.carry.weights[k] * indirect[r.carry.sources[k]];
            indirect[r.carry.carried[i]] = sum;
        }
        std::vector<glm::vec4> direct;
        occlusionPassAt(h, r, disks, s, int(DAO_PASS_GATHER), refinedVertices, nullptr, nullptr, &radiance, &direct);
        for (const RefinedVertex& rv : refined)
            indirect[rv.vertex] += rv.weight * (direct[rv.vertex] - indirect[rv.vertex]);
    }
    return indirect;
}

}  // namespace dao
