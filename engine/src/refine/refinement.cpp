// OpenSubdiv refinement of the cage: topology refiner + stencil tables per distinct primitive,
// refined faces, vertex-to-face adjacency, and the PrimvarRefiner reference.
#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>
#include <memory>
#include <string>

#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include "dao/error.h"
#include "dao/geometry.h"

namespace dao {

using namespace OpenSubdiv;

namespace {

thread_local std::string osdMessage;

void onOsdError(Far::ErrorType, const char* message) { osdMessage = message ? message : "unknown error"; }

}  // namespace

namespace {

Scheme schemeOf(const Cage& cage, const CagePart& part) {
    for (uint32_t f = 0; f < part.faceCount; ++f)
        if (cage.faceVertexCounts[part.firstFace + f] != 3) return Scheme::CatmullClark;
    return Scheme::Loop;
}

// With `withValues` (and a part that has values), the surface values are face-varying channel 0.
std::unique_ptr<Far::TopologyRefiner> makeRefiner(const Cage& cage, const CagePart& part, int level,
                                                  bool withValues = false) {
    Far::TopologyDescriptor desc;
    Far::TopologyDescriptor::FVarChannel channel;
    if (withValues && part.valueCount > 0) {
        channel.numValues = static_cast<int>(part.valueCount);
        channel.valueIndices = reinterpret_cast<const Far::Index*>(cage.faceValueIndices.data() + part.firstFaceIndex);
        desc.numFVarChannels = 1;
        desc.fvarChannels = &channel;
    }
    desc.numVertices = static_cast<int>(part.vertexCount);
    desc.numFaces = static_cast<int>(part.faceCount);
    desc.numVertsPerFace = reinterpret_cast<const int*>(cage.faceVertexCounts.data() + part.firstFace);
    desc.vertIndicesPerFace = reinterpret_cast<const Far::Index*>(cage.faceVertexIndices.data() + part.firstFaceIndex);

    Sdc::Options options;
    options.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
    // Texture coordinates smooth like the surface inside a chart, and a seam keeps its corners
    // (what Blender and Maya default to): the chart's boundary is a B-spline of its UVs.
    options.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_CORNERS_ONLY);
    const Sdc::SchemeType type = schemeOf(cage, part) == Scheme::Loop ? Sdc::SCHEME_LOOP : Sdc::SCHEME_CATMARK;
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    Far::SetErrorCallback(onOsdError);
    osdMessage.clear();
    std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(type, options)));
    if (!refiner)
        throw InputError("mesh " + std::to_string(part.mesh) + " primitive " + std::to_string(part.primitive) +
                         ": OpenSubdiv refuses its topology (" + osdMessage + ")");
    if (level > 0) refiner->RefineUniform(Far::TopologyRefiner::UniformOptions(level));
    return refiner;
}

// Stencils of one part, with sources local to the part.
struct PartStencils {
    std::vector<shader::StencilRange> ranges;
    std::vector<uint32_t> sources;
    std::vector<float> weights;
    std::vector<std::vector<uint32_t>> faces;  // refined faces, local indices
    std::vector<SurfaceValue> values;          // refined surface values (parts that have them)
    std::vector<std::vector<uint32_t>> faceValues;  // per refined face corner, into values
    ReceiverCarry carry;                       // local refined indices
};

// A refined vertex as a weighted sum of the vertices of the level above, for PrimvarRefiner.
// (Catmull-Clark edge and vertex points add already refined face points: those are sums too.)
struct ParentWeights {
    std::vector<std::pair<uint32_t, float>> terms;
    void Clear(void* = nullptr) { terms.clear(); }
    void AddWithWeight(const ParentWeights& src, float w) {
        for (const auto& term : src.terms) {
            const uint32_t parent = term.first;
            auto it = std::find_if(terms.begin(), terms.end(), [&](const auto& t) { return t.first == parent; });
            if (it != terms.end()) it->second += w * term.second;
            else terms.emplace_back(parent, w * term.second);
        }
    }
};

// Receivers at level - 1 (their vertex children at `level`) and the carry of every other vertex.
ReceiverCarry receiverCarry(const Far::TopologyRefiner& refiner, int level) {
    ReceiverCarry c;
    const int count = refiner.GetLevel(level).GetNumVertices();
    if (level == 0) {
        for (int v = 0; v < count; ++v) c.receivers.push_back(uint32_t(v));
        return c;
    }
    const Far::TopologyLevel& parent = refiner.GetLevel(level - 1);
    std::vector<ParentWeights> parents(parent.GetNumVertices()), children(count);
    std::vector<int> childOf(parent.GetNumVertices(), -1);
    std::vector<uint8_t> receives(count, 0);
    for (int v = 0; v < parent.GetNumVertices(); ++v) {
        parents[v].terms = {{uint32_t(v), 1.0f}};
        const Far::Index child = parent.GetVertexChildVertex(v);
        if (child < 0 || child >= count) throw InputError("OpenSubdiv returned an inconsistent refinement");
        childOf[v] = child;
        receives[child] = 1;
    }
    Far::PrimvarRefinerReal<float>(refiner).Interpolate(level, parents, children);
    for (int v = 0; v < count; ++v) {
        const auto& terms = children[v].terms;
        const bool weighted = std::any_of(terms.begin(), terms.end(), [](const auto& t) { return t.second != 0.0f; });
        if (receives[v] || !weighted) {  // (a child with no parent weight receives itself)
            c.receivers.push_back(uint32_t(v));
            continue;
        }
        c.carried.push_back(uint32_t(v));
        shader::StencilRange range{uint32_t(c.sources.size()), 0};
        // The parents the vertex lies between (an edge's two ends, a face's corners) are those the
        // subdivision weights at least half as much as its largest weight; the carry weights them
        // equally and lists the others at weight 0, for the refine list's spread (carrySpread).
        float most = 0.0f;
        uint32_t between = 0;
        for (const auto& [p, w] : terms) most = std::max(most, w);
        for (const auto& [p, w] : terms) between += w >= 0.5f * most ? 1u : 0u;
        for (const auto& [p, w] : terms)
            if (w != 0.0f) {
                c.sources.push_back(uint32_t(childOf[p]));
                c.weights.push_back(w >= 0.5f * most ? 1.0f / float(between) : 0.0f);
                range.count++;
            }
        c.ranges.push_back(range);
    }
    return c;
}

PartStencils partStencils(const Cage& cage, const CagePart& part, int level) {
    std::unique_ptr<Far::TopologyRefiner> refiner = makeRefiner(cage, part, level, true);
    PartStencils out;
    if (level == 0) {
        for (uint32_t v = 0; v < part.vertexCount; ++v) {
            out.ranges.push_back({v, 1});
            out.sources.push_back(v);
            out.weights.push_back(1.0f);
        }
    } else {
        // The float specialisation directly: Far::StencilTableFactory::Create static_casts the
        // base object it builds to StencilTable, which UBSan rightly reports as a bad downcast.
        using Factory = Far::StencilTableFactoryReal<float>;
        Factory::Options so;
        so.generateOffsets = true;
        so.generateIntermediateLevels = false;
        so.generateControlVerts = false;
        so.maxLevel = static_cast<unsigned>(level);
        std::unique_ptr<const Far::StencilTableReal<float>> table(Factory::Create(*refiner, so));
        const auto& sizes = table->GetSizes();
        const auto& offsets = table->GetOffsets();
        const auto& indices = table->GetControlIndices();
        const auto& weights = table->GetWeights();
        for (int s = 0; s < table->GetNumStencils(); ++s)
            out.ranges.push_back({static_cast<uint32_t>(offsets[s]), static_cast<uint32_t>(sizes[s])});
        // The factory may leave spare capacity at the end of its weight array: copy exactly the
        // entries the stencils use, so sources and weights stay aligned when parts concatenate.
        const size_t used = sizes.empty() ? 0 : size_t(offsets.back()) + size_t(sizes.back());
        if (indices.size() < used || weights.size() < used)
            throw InputError("mesh " + std::to_string(part.mesh) + ": OpenSubdiv returned an inconsistent stencil table");
        out.sources.assign(indices.begin(), indices.begin() + std::ptrdiff_t(used));
        out.weights.assign(weights.begin(), weights.begin() + std::ptrdiff_t(used));
    }
    const Far::TopologyLevel& last = refiner->GetLevel(level);
    if (static_cast<int>(out.ranges.size()) != last.GetNumVertices())
        throw InputError("mesh " + std::to_string(part.mesh) + ": OpenSubdiv stencil count does not match the refined level");
    for (int f = 0; f < last.GetNumFaces(); ++f) {
        Far::ConstIndexArray fv = last.GetFaceVertices(f);
        out.faces.emplace_back(fv.begin(), fv.end());
    }
    if (part.valueCount > 0) {  // the surface values, level by level (they do not move with the pose)
        out.values.assign(cage.values.begin() + part.firstValue, cage.values.begin() + part.firstValue + part.valueCount);
        Far::PrimvarRefinerReal<float> primvar(*refiner);
        for (int l = 1; l <= level; ++l) {
            std::vector<SurfaceValue> next(size_t(refiner->GetLevel(l).GetNumFVarValues(0)));
            primvar.InterpolateFaceVarying(l, out.values, next, 0);
            out.values.swap(next);
        }
        for (int f = 0; f < last.GetNumFaces(); ++f) {
            Far::ConstIndexArray fvv = last.GetFaceFVarValues(f, 0);
            out.faceValues.emplace_back(fvv.begin(), fvv.end());
            for (int v : fvv)
                if (v < 0 || size_t(v) >= out.values.size())
                    throw InputError("mesh " + std::to_string(part.mesh) + ": OpenSubdiv returned an inconsistent face-varying refinement");
        }
    }
    out.carry = receiverCarry(*refiner, level);
    return out;
}

}  // namespace

Refinement buildRefinement(const Cage& cage, int level) {
    if (level < 0 || level > 6) throw InputError("subdivision level " + std::to_string(level) + " is outside 0..6");
    // Every level multiplies the faces by 4 (quads and triangles alike): refuse before OpenSubdiv
    // allocates what the host does not have.
    const uint64_t refinedFaces = uint64_t(cage.faceVertexCounts.size()) << (2 * level);
    if (refinedFaces > kMaxRefinedFaces)
        throw InputError("subdivision level " + std::to_string(level) + " would make " + std::to_string(refinedFaces) +
                         " faces from " + std::to_string(cage.faceVertexCounts.size()) + " (the limit is " +
                         std::to_string(kMaxRefinedFaces) + "); use a lower level");
    Refinement r;
    r.level = level;
    // Instances of the same primitive share topology: compute stencils once per (mesh, primitive),
    // and once more for its mirrored instances (their faces wind the other way round).
    std::map<std::tuple<int, int, bool>, PartStencils> cache;
    for (const CagePart& part : cage.parts) {
        auto key = std::make_tuple(part.mesh, part.primitive, part.mirrored);
        auto it = cache.find(key);
        if (it == cache.end()) it = cache.emplace(key, partStencils(cage, part, level)).first;
        const PartStencils& ps = it->second;

        RefinedPart rp;
        rp.scheme = schemeOf(cage, part);
        rp.firstVertex = r.vertexCount();
        rp.vertexCount = static_cast<uint32_t>(ps.ranges.size());
        rp.firstFace = static_cast<uint32_t>(r.faces.size());
        const uint32_t sourceBase = static_cast<uint32_t>(r.stencilSources.size());
        for (const shader::StencilRange& range : ps.ranges) r.stencilRanges.push_back({range.begin + sourceBase, range.count});
        for (uint32_t s : ps.sources) r.stencilSources.push_back(s + part.firstVertex);
        r.stencilWeights.insert(r.stencilWeights.end(), ps.weights.begin(), ps.weights.end());
        // Surface points: the part's refined values, each with the vertex of the corners that use it.
        const uint32_t pointBase = static_cast<uint32_t>(r.surfacePoints.size());
        if (ps.values.empty()) {
            for (uint32_t v = 0; v < rp.vertexCount; ++v)
                r.surfacePoints.push_back({rp.firstVertex + v, 0u, glm::vec2(0.0f), part.baseColor});
        } else {
            r.surfacePoints.resize(pointBase + ps.values.size());
            for (size_t i = 0; i < ps.values.size(); ++i)
                r.surfacePoints[pointBase + i] = {DAO_NO_VERTEX, 0u, ps.values[i].uv, ps.values[i].color};
            for (size_t f = 0; f < ps.faces.size(); ++f)
                for (size_t k = 0; k < ps.faces[f].size(); ++k)
                    r.surfacePoints[pointBase + ps.faceValues[f][k]].vertex = rp.firstVertex + ps.faces[f][k];
            for (size_t i = pointBase; i < r.surfacePoints.size(); ++i)  // (a value no face uses)
                if (r.surfacePoints[i].vertex == DAO_NO_VERTEX) r.surfacePoints[i].vertex = rp.firstVertex;
        }
        SurfaceDraw draw{static_cast<uint32_t>(r.surfaceTriangles.size()), 0, part.texture};
        for (size_t fi = 0; fi < ps.faces.size(); ++fi) {
            const std::vector<uint32_t>& f = ps.faces[fi];
            const uint32_t b = rp.firstVertex;
            std::vector<uint32_t> points(f.size());
            for (size_t k = 0; k < f.size(); ++k) points[k] = pointBase + (ps.values.empty() ? f[k] : ps.faceValues[fi][k]);
            if (f.size() == 3 || f.size() == 4) {
                r.faces.push_back({f[0] + b, f[1] + b, f[2] + b, f.size() == 4 ? f[3] + b : DAO_NO_VERTEX});
                r.surfaceTriangles.insert(r.surfaceTriangles.end(), {points[0], points[1], points[2]});
                if (f.size() == 4) r.surfaceTriangles.insert(r.surfaceTriangles.end(), {points[0], points[2], points[3]});
            } else {  // n-gons (level 0 of a Catmull-Clark cage only): fan of triangles
                for (size_t k = 1; k + 1 < f.size(); ++k) {
                    r.faces.push_back({f[0] + b, f[k] + b, f[k + 1] + b, DAO_NO_VERTEX});
                    r.surfaceTriangles.insert(r.surfaceTriangles.end(), {points[0], points[k], points[k + 1]});
                }
            }
        }
        draw.indexCount = static_cast<uint32_t>(r.surfaceTriangles.size()) - draw.firstIndex;
        if (!r.draws.empty() && r.draws.back().texture == draw.texture &&
            r.draws.back().firstIndex + r.draws.back().indexCount == draw.firstIndex)
            r.draws.back().indexCount += draw.indexCount;
        else if (draw.indexCount > 0)
            r.draws.push_back(draw);
        rp.faceCount = static_cast<uint32_t>(r.faces.size()) - rp.firstFace;
        r.parts.push_back(rp);
        const uint32_t b = rp.firstVertex, carrySourceBase = static_cast<uint32_t>(r.carry.sources.size());
        for (uint32_t v : ps.carry.receivers) r.carry.receivers.push_back(v + b);
        for (uint32_t v : ps.carry.carried) r.carry.carried.push_back(v + b);
        for (const shader::StencilRange& range : ps.carry.ranges) r.carry.ranges.push_back({range.begin + carrySourceBase, range.count});
        for (uint32_t v : ps.carry.sources) r.carry.sources.push_back(v + b);
        r.carry.weights.insert(r.carry.weights.end(), ps.carry.weights.begin(), ps.carry.weights.end());
    }
    // Triangles for the raster pass, and the vertex -> face adjacency (CSR, faces ascending).
    std::vector<uint32_t> counts(r.vertexCount(), 0);
    for (const glm::uvec4& f : r.faces) {
        r.triangles.insert(r.triangles.end(), {f.x, f.y, f.z});
        if (f.w != DAO_NO_VERTEX) r.triangles.insert(r.triangles.end(), {f.x, f.z, f.w});
        for (int k = 0; k < 4; ++k)
            if (f[k] != DAO_NO_VERTEX) counts[f[k]]++;
    }
    r.adjacencyRanges.resize(r.vertexCount());
    uint32_t offset = 0;
    for (uint32_t v = 0; v < r.vertexCount(); ++v) {
        r.adjacencyRanges[v] = {offset, 0};
        offset += counts[v];
    }
    r.adjacentFaces.resize(offset);
    for (uint32_t fi = 0; fi < r.faces.size(); ++fi)
        for (int k = 0; k < 4; ++k) {
            uint32_t v = r.faces[fi][k];
            if (v == DAO_NO_VERTEX) continue;
            shader::AdjacencyRange& a = r.adjacencyRanges[v];
            r.adjacentFaces[a.begin + a.count++] = fi;
        }
    r.frameNeighbors.resize(r.vertexCount());
    for (uint32_t v = 0; v < r.vertexCount(); ++v) {
        r.frameNeighbors[v] = v;
        const shader::AdjacencyRange a = r.adjacencyRanges[v];
        if (a.count == 0) continue;
        const glm::uvec4 f = r.faces[r.adjacentFaces[a.begin]];
        const int corners = f.w == DAO_NO_VERTEX ? 3 : 4;
        for (int k = 0; k < corners; ++k)
            if (f[k] == v) r.frameNeighbors[v] = f[(k + 1) % corners];
    }
    std::vector<glm::vec3> rest(cage.vertices.size());
    for (size_t i = 0; i < rest.size(); ++i) rest[i] = glm::vec3(cage.vertices[i].restPosition);
    buildNearPolygons(r, applyStencils(r, rest));
    // Facing: a refined vertex is a sum of cage vertices of one connected component, so it takes
    // the classification of its first stencil source.
    const std::vector<uint8_t> cageSheet = openSheetVertices(cage);
    r.openSheet.resize(r.vertexCount());
    for (uint32_t v = 0; v < r.vertexCount(); ++v)
        r.openSheet[v] = r.stencilRanges[v].count > 0 ? cageSheet[r.stencilSources[r.stencilRanges[v].begin]] : 0;
    return r;
}

std::vector<glm::vec3> applyStencils(const Refinement& r, const std::vector<glm::vec3>& cagePositions) {
    std::vector<glm::vec3> out(r.vertexCount());
    for (uint32_t i = 0; i < r.vertexCount(); ++i) {
        glm::vec3 p(0.0f);
        const shader::StencilRange range = r.stencilRanges[i];
        for (uint32_t k = range.begin; k < range.begin + range.count; ++k)
            p += r.stencilWeights[k] * cagePositions[r.stencilSources[k]];
        out[i] = p;
    }
    return out;
}

void carryToRefined(const ReceiverCarry& c, std::vector<shader::Occlusion>& occlusion) {
    for (size_t i = 0; i < c.carried.size(); ++i) {
        glm::vec4 sum(0.0f);
        const shader::StencilRange range = c.ranges[i];
        for (uint32_t k = range.begin; k < range.begin + range.count; ++k)
            sum += c.weights[k] * occlusion[c.sources[k]].bentAccessibility;
        const float len = glm::length(glm::vec3(sum));
        const glm::vec3 bent = len > 0.0f ? glm::vec3(sum) / len : glm::vec3(occlusion[c.sources[range.begin]].bentAccessibility);
        occlusion[c.carried[i]].bentAccessibility = glm::vec4(bent, sum.w);
    }
}

std::vector<RefinedVertex> refineByTolerance(const ReceiverCarry& c, const std::vector<shader::Occlusion>& occlusion,
                                             float tolerance) {
    std::vector<RefinedVertex> refined;
    for (size_t i = 0; i < c.carried.size(); ++i) {
        glm::vec4 spread(2.0f, -1.0f, 2.0f, -1.0f);
        float carried = 0.0f;
        const shader::StencilRange range = c.ranges[i];
        for (uint32_t k = range.begin; k < range.begin + range.count; ++k) {
            const float a = occlusion[c.sources[k]].bentAccessibility.w;
            carried += c.weights[k] * a;
            spread = shader::carryRange(spread, a, c.weights[k]);
        }
        const float weight = shader::refineWeight(shader::carrySpread(spread, carried), tolerance);
        if (weight > 0.0f) refined.push_back({c.carried[i], weight});
    }
    return refined;
}

namespace {

struct Point {
    glm::vec3 p{0.0f};
    void Clear(void* = nullptr) { p = glm::vec3(0.0f); }
    void AddWithWeight(const Point& src, float w) { p += w * src.p; }
};

}  // namespace

std::vector<glm::vec3> refineOnCpu(const Cage& cage, int level, const std::vector<glm::vec3>& cagePositions) {
    std::vector<glm::vec3> out;
    for (const CagePart& part : cage.parts) {
        std::unique_ptr<Far::TopologyRefiner> refiner = makeRefiner(cage, part, level);
        std::vector<Point> current(part.vertexCount);
        for (uint32_t v = 0; v < part.vertexCount; ++v) current[v].p = cagePositions[part.firstVertex + v];
        Far::PrimvarRefiner primvar(*refiner);
        for (int l = 1; l <= level; ++l) {
            std::vector<Point> next(refiner->GetLevel(l).GetNumVertices());
            primvar.Interpolate(l, current, next);
            current.swap(next);
        }
        for (const Point& q : current) out.push_back(q.p);
    }
    return out;
}

}  // namespace dao
