// The disk hierarchy: bottom-up clustering by normal similarity and proximity (seed thesis,
// Algorithm 1), with a uniform grid per level so each level costs O(n).
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "dao/error.h"
#include "dao/occlusion.h"

namespace dao {

namespace {

struct BuildNode {
    glm::vec3 position{0.0f};
    glm::vec3 normal{0.0f, 0.0f, 1.0f};
    float area = 0.0f;
    uint32_t childFirst = 0, childCount = 0;  // range in the level below (after its permutation)
    uint32_t vertex = DAO_NO_VERTEX;          // leaves only
    bool openSheet = false;
};

uint64_t spread3(uint64_t x) {  // 21 bits -> every third bit
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
}

uint64_t cellKey(int x, int y, int z) {
    // Cells are offset into [0, 2^21) per axis; the grid never has more cells than that per axis.
    return (uint64_t(uint32_t(x) & 0x1fffff) << 42) | (uint64_t(uint32_t(y) & 0x1fffff) << 21) |
           uint64_t(uint32_t(z) & 0x1fffff);
}

// Groups one level: returns the groups (indices into `level`), each the reference node first.
std::vector<std::vector<uint32_t>> groupLevel(const std::vector<BuildNode>& level, const HierarchySettings& s) {
    const uint32_t n = static_cast<uint32_t>(level.size());
    const uint32_t k = std::max(2u, s.childrenPerCluster);
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    std::vector<float> areas(n);
    for (uint32_t i = 0; i < n; ++i) {
        lo = glm::min(lo, level[i].position);
        hi = glm::max(hi, level[i].position);
        areas[i] = level[i].area;
    }
    const float extent = std::max(glm::length(hi - lo), 1e-20f);
    // A cell holds about k nodes of a surface: side sqrt(k * typical area). The median, not the
    // mean: one huge disk (a coarse floor) must not put most nodes into one cell. Limited so that
    // the grid has at most about 1e6 cells per axis.
    std::nth_element(areas.begin(), areas.begin() + n / 2, areas.end());
    const float cell = std::max(std::sqrt(float(k) * std::max(areas[n / 2], 0.0f)), extent * 1e-6f);
    auto cellOf = [&](glm::vec3 p) { return glm::ivec3(glm::floor((p - lo) / cell)); };

    // Nodes sorted by cell; cell -> first index into `sorted`.
    std::vector<uint64_t> keys(n);
    for (uint32_t i = 0; i < n; ++i) {
        const glm::ivec3 c = cellOf(level[i].position);
        keys[i] = cellKey(c.x, c.y, c.z);
    }
    std::vector<uint32_t> sorted(n);
    std::iota(sorted.begin(), sorted.end(), 0u);
    std::sort(sorted.begin(), sorted.end(), [&](uint32_t a, uint32_t b) { return keys[a] < keys[b] || (keys[a] == keys[b] && a < b); });
    std::unordered_map<uint64_t, uint32_t> cellStart;
    cellStart.reserve(n);
    for (uint32_t i = 0; i < n; ++i)
        if (i == 0 || keys[sorted[i]] != keys[sorted[i - 1]]) cellStart.emplace(keys[sorted[i]], i);

    // Reference nodes are taken in Morton order, so groups form in a spatially coherent sweep.
    std::vector<uint64_t> morton(n);
    const glm::vec3 scale = glm::vec3(float((1 << 21) - 1)) / glm::max(hi - lo, glm::vec3(1e-20f));
    for (uint32_t i = 0; i < n; ++i) {
        const glm::uvec3 q = glm::uvec3((level[i].position - lo) * scale);
        morton[i] = spread3(q.x) << 2 | spread3(q.y) << 1 | spread3(q.z);
    }
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return morton[a] < morton[b] || (morton[a] == morton[b] && a < b); });

    std::vector<uint8_t> used(n, 0);
    std::vector<std::vector<uint32_t>> groups;
    std::vector<std::pair<float, uint32_t>> candidates;
    const int maxRing = 2;
    for (uint32_t ref : order) {
        if (used[ref]) continue;
        used[ref] = 1;
        const BuildNode& r = level[ref];
        const glm::ivec3 c = cellOf(r.position);
        candidates.clear();
        for (int ring = 0; ring <= maxRing; ++ring) {
            for (int dx = -ring; dx <= ring; ++dx)
                for (int dy = -ring; dy <= ring; ++dy)
                    for (int dz = -ring; dz <= ring; ++dz) {
                        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
                        auto it = cellStart.find(cellKey(c.x + dx, c.y + dy, c.z + dz));
                        if (it == cellStart.end()) continue;
                        const uint64_t key = it->first;
                        for (uint32_t j = it->second; j < n && keys[sorted[j]] == key; ++j) {
                            const uint32_t o = sorted[j];
                            if (used[o] || level[o].openSheet != r.openSheet ||
                                glm::dot(level[o].normal, r.normal) <= s.normalThreshold)
                                continue;
                            const glm::vec3 d = level[o].position - r.position;
                            candidates.emplace_back(glm::dot(d, d), o);
                        }
                    }
            // Every node closer than ring * cell has been seen once the rings up to `ring` are done.
            if (candidates.size() >= k - 1) {
                std::nth_element(candidates.begin(), candidates.begin() + (k - 2), candidates.end());
                const float reach = float(ring) * cell;
                if (candidates[k - 2].first <= reach * reach) break;
            }
        }
        const size_t take = std::min<size_t>(k - 1, candidates.size());
        std::partial_sort(candidates.begin(), candidates.begin() + std::ptrdiff_t(take), candidates.end());
        std::vector<uint32_t> group{ref};
        for (size_t i = 0; i < take; ++i) {
            group.push_back(candidates[i].second);
            used[candidates[i].second] = 1;
        }
        groups.push_back(std::move(group));
    }
    return groups;
}

BuildNode clusterOf(const std::vector<BuildNode>& children, uint32_t first, uint32_t count) {
    BuildNode c;
    glm::vec3 p(0.0f), nsum(0.0f);
    float area = 0.0f;
    for (uint32_t i = first; i < first + count; ++i) {
        area += children[i].area;
        p += children[i].area * children[i].position;
        nsum += children[i].area * children[i].normal;
    }
    c.area = area;
    c.position = area > 0.0f ? p / area : children[first].position;
    const float len = glm::length(nsum);
    c.normal = len > 0.0f ? nsum / len : children[first].normal;
    c.childFirst = first;
    c.childCount = count;
    c.openSheet = children[first].openSheet;  // groups never mix open and closed
    return c;
}

}  // namespace

Hierarchy buildHierarchy(const std::vector<shader::Disk>& disks, const HierarchySettings& settings,
                         const std::vector<uint8_t>& openSheet, const std::vector<uint8_t>& buried) {
    for (const shader::Disk& d : disks)
        if (!std::isfinite(d.positionArea.x) || !std::isfinite(d.positionArea.y) || !std::isfinite(d.positionArea.z) ||
            !std::isfinite(d.positionArea.w) || !std::isfinite(d.normal.x) || !std::isfinite(d.normal.y) ||
            !std::isfinite(d.normal.z))
            throw InputError("the posed surface has non-finite positions or areas (coordinates too large?)");
    std::vector<std::vector<BuildNode>> levels(1);
    levels[0].resize(disks.size());
    for (size_t i = 0; i < disks.size(); ++i) {
        BuildNode& b = levels[0][i];
        b.position = glm::vec3(disks[i].positionArea);
        b.area = disks[i].positionArea.w;
        b.normal = glm::vec3(disks[i].normal);
        b.vertex = static_cast<uint32_t>(i);
        b.openSheet = i < openSheet.size() && openSheet[i] != 0;
    }
    while (levels.back().size() > std::max(1u, settings.topLevelSize)) {
        std::vector<BuildNode>& current = levels.back();
        const std::vector<std::vector<uint32_t>> groups = groupLevel(current, settings);
        if (groups.size() == current.size()) break;  // no node found a similar neighbour
        // Permute the current level so each group's members are contiguous, then build the parents.
        std::vector<BuildNode> permuted;
        permuted.reserve(current.size());
        std::vector<BuildNode> parents;
        parents.reserve(groups.size());
        for (const std::vector<uint32_t>& g : groups) {
            const uint32_t first = static_cast<uint32_t>(permuted.size());
            for (uint32_t i : g) permuted.push_back(current[i]);
            parents.push_back(clusterOf(permuted, first, static_cast<uint32_t>(g.size())));
        }
        current = std::move(permuted);
        levels.push_back(std::move(parents));
    }

    Hierarchy h;
    uint32_t offset = 0;
    for (const auto& level : levels) {
        h.levels.push_back({offset, static_cast<uint32_t>(level.size())});
        offset += static_cast<uint32_t>(level.size());
    }
    h.nodes.resize(offset);
    h.leafOfVertex.assign(disks.size(), DAO_NO_VERTEX);
    for (size_t l = 0; l < levels.size(); ++l)
        for (uint32_t i = 0; i < levels[l].size(); ++i) {
            const BuildNode& b = levels[l][i];
            shader::DiskNode& node = h.nodes[h.levels[l].first + i];
            node.positionArea = glm::vec4(b.position, b.area);
            node.normalRadius = glm::vec4(b.normal, 0.0f);
            node.accessibility = glm::vec4(1.0f, 0.0f, 0.0f, 0.0f);
            const uint32_t firstChild = l == 0 ? DAO_NO_NODE : h.levels[l - 1].first + b.childFirst;
            const uint32_t vertex = l == 0 ? b.vertex : DAO_VERTEX_MASK;
            const bool hidden = l == 0 && settings.dropBuriedEmitters && b.vertex < buried.size() && buried[b.vertex];
            node.links = glm::uvec4(firstChild, DAO_NO_NODE, b.childCount,
                                    vertex | (b.openSheet ? DAO_OPEN_SHEET_BIT : 0u) | (hidden ? DAO_BURIED_BIT : 0u));
            if (l == 0) h.leafOfVertex[b.vertex] = h.levels[0].first + i;
            if (hidden) ++h.buriedLeaves;
        }
    // Stackless walk: next = the next sibling, or the parent's next for the last child; top-level
    // nodes are siblings under a virtual root. Filled top-down so parents are done first.
    const Hierarchy::Level top = h.levels.back();
    for (uint32_t i = 0; i < top.count; ++i)
        h.nodes[top.first + i].links.y = i + 1 < top.count ? top.first + i + 1 : DAO_NO_NODE;
    for (size_t l = h.levels.size(); l-- > 1;)
        for (uint32_t i = 0; i < h.levels[l].count; ++i) {
            const shader::DiskNode& parent = h.nodes[h.levels[l].first + i];
            const uint32_t first = shader::nodeFirstChild(parent.links), count = shader::nodeChildCount(parent.links);
            for (uint32_t c = 0; c < count; ++c)
                h.nodes[first + c].links.y = c + 1 < count ? first + c + 1 : shader::nodeNext(parent.links);
        }
    h.root = top.count > 0 ? top.first : DAO_NO_NODE;
    return h;
}

std::vector<uint32_t> Hierarchy::clusterOfVertex(uint32_t level) const {
    std::vector<uint32_t> parent(nodes.size(), DAO_NO_NODE);
    for (uint32_t i = 0; i < nodes.size(); ++i)
        if (!shader::nodeIsLeaf(nodes[i].links))
            for (uint32_t c = 0; c < shader::nodeChildCount(nodes[i].links); ++c) parent[shader::nodeFirstChild(nodes[i].links) + c] = i;
    std::vector<uint32_t> out(leafOfVertex.size());
    for (size_t v = 0; v < leafOfVertex.size(); ++v) {
        uint32_t node = leafOfVertex[v];
        for (uint32_t l = 0; l < level && parent[node] != DAO_NO_NODE; ++l) node = parent[node];
        out[v] = node;
    }
    return out;
}

}  // namespace dao
