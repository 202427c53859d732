// dao: the scene-wide control cage (welded, skinnable) and its OpenSubdiv refinement.
//
// The cage concatenates every (instance, primitive) of the scene. Each part is welded: vertices
// with bit-identical positions (and the same morph displacements) become one cage vertex, so UV
// and normal seams do not crack the subdivided surface. Static meshes are "skinned" by a single palette matrix (their node's world
// matrix), so one skin dispatch poses the whole scene.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "dao/scene.h"
#include "shared.h"

namespace dao {

/// One welded primitive of one instance.
struct CagePart {
    int instance = -1;
    int mesh = -1;
    int primitive = -1;
    uint32_t firstVertex = 0, vertexCount = 0;  ///< range in Cage::vertices
    uint32_t firstFace = 0, faceCount = 0;      ///< range in Cage::faceVertexCounts
    uint32_t firstFaceIndex = 0;                ///< start in Cage::faceVertexIndices
    glm::vec4 baseColor{1.0f};
    /// Face-varying surface values (texture coordinates, colour): Cage::values[firstValue ..
    /// firstValue + valueCount), indexed per face corner by Cage::faceValueIndices. A part without
    /// texture coordinates and vertex colours has none (valueCount 0): its colour is baseColor.
    uint32_t firstValue = 0, valueCount = 0;
    int texture = -1;  ///< index into Cage::textures of its base colour texture; -1 for none
    bool mirrored = false;  ///< its instance mirrors (buildCage): the faces are wound the other way round
};

/// What a surface carries beside its position, per face corner: a UV seam or a colour seam splits
/// the values of a vertex that the position weld joins. Interpolated as OpenSubdiv face-varying
/// data (Clear and AddWithWeight are what Far::PrimvarRefiner calls).
struct SurfaceValue {
    glm::vec2 uv{0.0f};
    glm::vec4 color{1.0f};  ///< linear: baseColorFactor times COLOR_0
    void Clear(void* = nullptr) {
        uv = glm::vec2(0.0f);
        color = glm::vec4(0.0f);
    }
    void AddWithWeight(const SurfaceValue& src, float w) {
        uv += w * src.uv;
        color += w * src.color;
    }
};

/// A base colour texture as the cage draws it: one of Cage::images (decoded, RGBA8 sRGB) and a
/// sampler. Textures that share an image share its pixels.
struct CageTexture {
    uint32_t image = 0;
    TextureSampler sampler;
};

struct Cage {
    std::vector<shader::CageVertex> vertices;  ///< joints already offset into the scene palette
    std::vector<uint32_t> faceVertexCounts;
    std::vector<uint32_t> faceVertexIndices;   ///< local to the part (0 .. part.vertexCount)
    std::vector<SurfaceValue> values;          ///< face-varying values of the parts that have them
    std::vector<uint32_t> faceValueIndices;    ///< parallel to faceVertexIndices, local to the part (0 for a part without values)
    std::vector<CagePart> parts;
    std::vector<CageTexture> textures;         ///< the base colour textures the parts use
    std::vector<Image> images;                 ///< their images, each once
    std::vector<Instance> instances;
    std::vector<uint32_t> paletteBase;         ///< per instance: first matrix in the palette
    uint32_t paletteSize = 0;
    std::vector<shader::InfluenceRange> influenceRanges;  ///< per cage vertex: its influences beyond the first four
    std::vector<shader::Influence> influences;          ///< joints already offset into the scene palette
    /// Morph targets: per cage vertex its non-zero displacements (each with its scene-wide target),
    /// and per instance the first of its mesh's targets among the morphTargetCount of the scene.
    std::vector<shader::MorphRange> morphRanges;
    std::vector<shader::MorphDelta> morphDeltas;
    std::vector<uint32_t> morphBase;
    uint32_t morphTargetCount = 0;
};

/// Welds and concatenates every primitive of every instance. Degenerate faces (a vertex repeated
/// after welding) are dropped and unreferenced vertices removed. A static instance whose node's
/// world matrix at the rest pose has a negative determinant (a mirror) gets its faces' winding
/// reversed, so front faces stay counter-clockwise in world space, as glTF specifies. Throws
/// InputError when nothing is left to draw.
Cage buildCage(const Scene& scene);

/// The scene-wide joint palette at a pose: instancePalette() of each instance, concatenated.
std::vector<glm::mat4> scenePalette(const Scene& scene, const Cage& cage, const std::vector<glm::mat4>& world);

/// The scene-wide morph weights (Cage::morphTargetCount) from every node's (poseMorphWeights).
std::vector<float> sceneMorphWeights(const Cage& cage, const std::vector<std::vector<float>>& nodeWeights);

/// CPU morphing and linear blend skinning of the whole cage (reference for tests, and bounds for
/// the camera): each rest position plus its weighted morph displacements, then skinned. Empty
/// morphWeights: no morphing.
std::vector<glm::vec3> skinCage(const Cage& cage, const std::vector<glm::mat4>& palette,
                                const std::vector<float>& morphWeights = {});

/// Faces sampled per connected component by openSheetVertices.
constexpr size_t kFacingSamples = 128;

/// Which cage vertices belong to an open sheet (a ground plane, a cape), per cage vertex: such
/// surfaces cast shadow from both faces under the `auto` facing rule, every other surface from its
/// back faces only. Decided per connected component of each part (faces joined by shared
/// vertices), at the rest pose, by the question "does this surface have a far side?": from the
/// centres of up to kFacingSamples of its faces, a ray along -normal either meets another face of
/// the same component (a closed body, also one with holes; an open tube; a shell around a volume)
/// or leaves (a floor, a cape, a bowl seen from inside). A component is an open sheet when less than
/// half of the sampled area meets its own far side.
std::vector<uint8_t> openSheetVertices(const Cage& cage);

struct Refinement;

/// Which refined vertices lie inside another closed body (a part pushed into another, a joint
/// cap inside the limb it turns in), at the given cage positions (a posed cage, in world space):
/// a cage vertex is inside when its generalised winding number (Barill et al.'s fast evaluation)
/// with respect to some closed component (openSheetVertices says which are closed) other than its
/// own exceeds 0.5 in magnitude, and a refined vertex when every cage vertex of its stencil is. Such disks are hidden
/// behind the body around them, which casts their shadow already; the hierarchy takes them out of
/// the emitters (HierarchySettings::dropBuriedEmitters). They still receive. With candidates (one
/// per refined vertex), only the vertices it marks are tested; the others come back 0.
std::vector<uint8_t> buriedVertices(const Cage& cage, const Refinement& refinement,
                                    const std::vector<glm::vec3>& cagePositions,
                                    const std::vector<uint8_t>& candidates = {});

enum class Scheme { Loop, CatmullClark };

/// surfaceTriangles[firstIndex .. firstIndex + indexCount) drawn with one base colour texture.
struct SurfaceDraw {
    uint32_t firstIndex = 0, indexCount = 0;
    int texture = -1;  ///< index into Cage::textures; -1 for none
    /// The triangles are closed, outward-wound surfaces (splitClosedDraws): the raster pass culls
    /// their back faces, which only the inside of the body could see. Otherwise both sides are drawn.
    bool cullBackFaces = false;
};

struct RefinedPart {
    uint32_t firstVertex = 0, vertexCount = 0;
    uint32_t firstFace = 0, faceCount = 0;
    Scheme scheme = Scheme::Loop;
};

/// Receivers one level coarser (OcclusionSettings::coarseReceivers): at level L >= 1 only the
/// vertex children of level L - 1 receive (about a quarter of the vertices for quads, half for
/// triangles). Every other refined vertex (an edge or face child) takes the mean of the results of
/// the parents it lies between, each read at its vertex child: the two ends of its edge, or the
/// corners of its face. Those are the parents to which Far::PrimvarRefiner's L - 1 -> L weights
/// give at least half of their largest weight. The subdivision's other parents (a Loop edge's two
/// opposite corners) are listed at weight 0: the refine list reads them (carrySpread in
/// shaders/shared.h). Carried this way rather than with the subdivision's own weights, the
/// vertices where accessibility bends are refined and the others carried more accurately: the same
/// tolerance computes a quarter fewer vertices directly at CesiumMan subdiv 1 and 40 % fewer at
/// subdiv 2, and both are more accurate (docs/PERFORMANCE.md, session 22). At level 0 every vertex
/// receives and nothing is carried.
struct ReceiverCarry {
    std::vector<uint32_t> receivers;                  ///< refined vertices that receive, ascending
    std::vector<uint32_t> carried;                    ///< the other refined vertices, ascending
    std::vector<shader::StencilRange> ranges;         ///< one per carried vertex, into sources/weights
    std::vector<uint32_t> sources;                    ///< receivers (refined vertex indices)
    std::vector<float> weights;                       ///< 1 / (parents between) or 0, per source
};

/// The refined surface of the whole cage at one level: stencils (refined vertex = weighted sum of
/// cage vertices, from Far::StencilTableFactory), refined faces, and the vertex-to-face adjacency
/// the disks pass gathers over. Built once at load; only positions change per frame.
struct Refinement {
    int level = 0;
    std::vector<shader::StencilRange> stencilRanges;  ///< one per refined vertex
    std::vector<uint32_t> stencilSources;             ///< global cage vertex indices
    std::vector<float> stencilWeights;
    std::vector<glm::uvec4> faces;                    ///< triangles have w = DAO_NO_VERTEX
    std::vector<uint32_t> triangles;                  ///< faces split into triangles (the ray-traced reference, PLY)
    std::vector<shader::AdjacencyRange> adjacencyRanges;  ///< one per refined vertex
    std::vector<uint32_t> adjacentFaces;              ///< indices into faces, ascending per vertex
    /// One per refined vertex: the corner after it in its first adjacent face (the vertex itself
    /// when it has none). The direction to it, in the vertex's tangent plane, is the first axis of
    /// the receiver's direction bins and coverage cells (frameTangent in shaders/shared.h), so the
    /// bins turn with the surface.
    std::vector<uint32_t> frameNeighbors;
    /// The near field's polygons (buildNearPolygons): the faces, with pairs of adjacent, nearly
    /// coplanar triangles of Loop parts joined into quads. Every polygon belongs to exactly one of its corners,
    /// and a near leaf casts the polygons its vertex owns (so each face is cast once, not once per
    /// corner).
    std::vector<glm::uvec4> nearPolygons;             ///< triangles have w = DAO_NO_VERTEX; joined quads DAO_JOINED_QUAD_BIT in w
    std::vector<shader::AdjacencyRange> ownedRanges;  ///< one per refined vertex, into ownedPolygons
    std::vector<glm::uvec4> ownedPolygons;            ///< nearPolygons grouped by owner, in polygon order
    /// What the raster pass draws: a refined vertex with one of its surface values (a vertex on a
    /// UV seam has one per side). A part without values has one per vertex, its base colour.
    std::vector<shader::SurfacePoint> surfacePoints;
    std::vector<uint32_t> surfaceTriangles;           ///< triangles over surfacePoints (as `triangles` over vertices, until splitClosedDraws reorders them within each draw)
    std::vector<SurfaceDraw> draws;                   ///< runs of surfaceTriangles with one texture
    std::vector<uint8_t> openSheet;                   ///< per refined vertex: openSheetVertices() of its cage vertex
    std::vector<RefinedPart> parts;                   ///< one per cage part
    ReceiverCarry carry;                              ///< receivers at level - 1 and the carry to this level

    uint32_t vertexCount() const { return static_cast<uint32_t>(stencilRanges.size()); }
};

/// Refined vertex v's frame neighbour (Refinement::frameNeighbors), or v itself where the refinement
/// has none for it (one built by hand) or names no vertex of it.
inline uint32_t frameNeighborOf(const Refinement& r, uint32_t v) {
    const uint32_t n = v < r.frameNeighbors.size() ? r.frameNeighbors[v] : v;
    return n < r.vertexCount() ? n : v;
}

/// Most refined faces buildRefinement accepts (about 1.6 GB of faces, stencils and adjacency).
constexpr uint64_t kMaxRefinedFaces = 16u << 20;

/// Loop for parts made only of triangles, Catmull-Clark otherwise; boundaries interpolate edges
/// and corners. Level 0 is the cage itself (identity stencils). Throws InputError when OpenSubdiv
/// refuses a part's topology, when level is outside [0, 6], or when the refined surface would have
/// more than kMaxRefinedFaces faces.
Refinement buildRefinement(const Cage& cage, int level);

/// The base colour of every refined vertex, averaged over its disk (the light it reflects for the
/// indirect light): the mean over its surface points (one per side of a UV seam) of the point's
/// colour (factor x COLOR_0) times its texture's texel at the point's UV (nearest, repeating,
/// sRGB decoded). Linear RGB; w = 1.
std::vector<glm::vec4> vertexAlbedo(const Cage& cage, const Refinement& refinement);

/// Two triangles of the near field join into one quad when their rest-pose normals are closer
/// than this cosine (about 26 degrees).
constexpr float kNearPairCosine = 0.9f;

/// Refinement::nearPolygons, ownedRanges and ownedPolygons from the faces (and parts), pairing the
/// triangles of Loop parts in the pose `rest` (the refined vertices' rest positions). Lambert's formula integrates over the
/// boundary, so a joined quad casts what its two triangles cast wherever both face the receiver
/// the same way.
void buildNearPolygons(Refinement& refinement, const std::vector<glm::vec3>& rest);

/// Per triangle (three vertex indices each) whether its connected component (triangles joined by
/// shared edges) is closed and wound outwards: every edge is used by exactly two of its triangles,
/// once in each direction, and its signed volume at `positions` is positive. From outside such a
/// body its back faces are always hidden behind its front faces. An open sheet, a tube, a
/// non-manifold edge, inconsistent or inward winding (a body wound inside out in the given pose)
/// or a non-finite position give 0.
std::vector<uint8_t> closedOutwardTriangles(const std::vector<uint32_t>& triangleVertices,
                                            const std::vector<glm::vec3>& positions);

/// Splits every draw of the refinement into the triangles of closedOutwardTriangles (first, with
/// SurfaceDraw::cullBackFaces) and the others, reordering surfaceTriangles within each draw.
/// `positions`: the refined vertices in a pose (PreparedScene uses the clip's start). On llvmpipe
/// a culled triangle skips the triangle setup, which is most of the raster pass's cost.
void splitClosedDraws(Refinement& refinement, const std::vector<glm::vec3>& positions);

/// Applies the stencils on the CPU (same sum as shaders/stencil.comp).
std::vector<glm::vec3> applyStencils(const Refinement& refinement, const std::vector<glm::vec3>& cagePositions);

/// Carries the receivers' results to every other refined vertex (same sum as shaders/carry.comp):
/// accessibility is the weighted sum, the bent normal the normalised weighted sum.
void carryToRefined(const ReceiverCarry& carry, std::vector<shader::Occlusion>& occlusion);

/// A carried vertex that also receives, and how much of its own result replaces the carried one.
struct RefinedVertex {
    uint32_t vertex = 0;
    float weight = 0.0f;  ///< refineWeight in shared.h: 0 < weight <= 1
};

/// The carried vertices (ascending) whose parents' accessibility changes or bends by about
/// `tolerance` or more (carrySpread and refineWeight > 0 in shaders/shared.h): there the carry is
/// unreliable and the vertex receives itself (same test as shaders/carry.comp).
std::vector<RefinedVertex> refineByTolerance(const ReceiverCarry& carry, const std::vector<shader::Occlusion>& occlusion,
                                             float tolerance);

/// Independent CPU refinement of posed cage positions with Far::PrimvarRefiner (no stencil
/// tables): the reference the GPU stencil pass is tested against. Same vertex order as
/// buildRefinement.
std::vector<glm::vec3> refineOnCpu(const Cage& cage, int level, const std::vector<glm::vec3>& cagePositions);

}  // namespace dao
