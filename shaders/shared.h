// dao: structs and constants shared by C++ and GLSL, written once.
//
// Included by every shader (GL_GOOGLE_include_directive) and by the engine's C++ code. All storage
// buffers use std430 with members packed into 16-byte vectors, so the C++ and GLSL layouts agree;
// engine/src/gpu/shared_layout.cpp static_asserts the sizes and offsets.
#ifndef DAO_SHARED_H
#define DAO_SHARED_H

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/packing.hpp>
namespace dao::shader {
using uint = uint32_t;
using vec2 = glm::vec2;
using vec4 = glm::vec4;
using uvec4 = glm::uvec4;
using vec3 = glm::vec3;
using mat4 = glm::mat4;
using glm::abs;
using glm::atan;
using glm::clamp;
using glm::cross;
using glm::dot;
using glm::equal;
using glm::floor;
using glm::inversesqrt;
using glm::length;
using glm::max;
using glm::min;
using glm::normalize;
using glm::packHalf2x16;
using glm::unpackHalf2x16;
using glm::floatBitsToUint;
using glm::uintBitsToFloat;
using glm::sqrt;
#define DAO_FN inline
#else
#define DAO_FN
#endif

// Workgroup size of every 1-D compute pass.
#define DAO_GROUP_SIZE 64

#ifndef __cplusplus
// Index of this invocation in a 1-D pass. gpu::ComputePipeline::dispatch lays the groups out as a
// 2-D grid when one row would exceed the device's maxComputeWorkGroupCount[0] (65535 on many
// devices: 4.2M items at 64 per group), so the index folds the rows back into one line.
#define DAO_INVOCATION_INDEX \
    ((gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x) * DAO_GROUP_SIZE + gl_LocalInvocationID.x)
#endif

// A triangle face stored in a uvec4 has this in .w (quads use all four).
#define DAO_NO_VERTEX 0xFFFFFFFFu
// No node: a leaf's first child, and the node after the last of a walk (DiskNode.links).
#define DAO_NO_NODE 0xFFFFFFFFu

// Shading modes of the raster pass (dao-render --mode).
#define DAO_MODE_SHADED 0u
#define DAO_MODE_NORMALS 1u
#define DAO_MODE_AO 2u
#define DAO_MODE_BENT 3u
#define DAO_MODE_CLUSTERS 4u
#define DAO_MODE_ALBEDO 5u  // the base colour alone, unlit (texture x COLOR_0 x factor)

// Descriptor bindings (set 0) of every pass: the shaders' layout(binding = ...) and the C++ code
// that fills each set (gpu::Binding) use these names; *_BINDINGS is the count.
#define DAO_SKIN_CAGE 0
#define DAO_SKIN_PALETTE 1
#define DAO_SKIN_SKINNED 2
#define DAO_SKIN_MORPH_RANGES 3
#define DAO_SKIN_MORPH_DELTAS 4
#define DAO_SKIN_MORPH_WEIGHTS 5
#define DAO_SKIN_INFLUENCE_RANGES 6
#define DAO_SKIN_INFLUENCES 7
#define DAO_SKIN_BINDINGS 8
#define DAO_STENCIL_SKINNED 0
#define DAO_STENCIL_RANGES 1
#define DAO_STENCIL_SOURCES 2
#define DAO_STENCIL_WEIGHTS 3
#define DAO_STENCIL_REFINED 4
#define DAO_STENCIL_BINDINGS 5
#define DAO_DISKS_REFINED 0
#define DAO_DISKS_FACES 1
#define DAO_DISKS_RANGES 2
#define DAO_DISKS_ADJACENT_FACES 3
#define DAO_DISKS_DISKS 4
#define DAO_DISKS_OWNED_RANGES 5
#define DAO_DISKS_OWNED_POLYGONS 6
#define DAO_DISKS_BINDINGS 7
#define DAO_REFIT_DISKS 0
#define DAO_REFIT_PASS1 1
#define DAO_REFIT_NODES 2
#define DAO_REFIT_ALBEDO 3
#define DAO_REFIT_FINAL 4
#define DAO_REFIT_INDIRECT 5
#define DAO_REFIT_RADIANCE 6
#define DAO_REFIT_BINDINGS 7
#define DAO_OCCLUSION_DISKS 0
#define DAO_OCCLUSION_NODES 1
#define DAO_OCCLUSION_PASS1 2
#define DAO_OCCLUSION_FINAL 3
#define DAO_OCCLUSION_EVALUATIONS 4
#define DAO_OCCLUSION_OWNED_RANGES 5
#define DAO_OCCLUSION_OWNED_POLYGONS 6
#define DAO_OCCLUSION_BRUTE_STATES 7
#define DAO_OCCLUSION_RECEIVER_LEAVES 8
#define DAO_OCCLUSION_REFINE_LIST 9
#define DAO_OCCLUSION_RADIANCE 10
#define DAO_OCCLUSION_INDIRECT 11
// Uniform texel buffers, for the loads at per-lane indices (gpu::Binding says why): the owned
// ranges as RG32UI texels and the owned polygons as RGBA32UI (bindings 5 and 6 above), and the
// nodes and disks again: nodes as RGBA32F texels, four per node (texel 4i + k is the node's k-th
// vec4), and the same as RGBA32UI for the links (texel 4i + 2); disks as RGBA32F, two per disk.
#define DAO_OCCLUSION_NODE_TEXELS 12
#define DAO_OCCLUSION_NODE_LINK_TEXELS 13
#define DAO_OCCLUSION_DISK_TEXELS 14
// A storage buffer again: Refinement::frameNeighbors, read once per invocation (frameTangent).
#define DAO_OCCLUSION_FRAME_NEIGHBORS 15
// And the clip's darkness per refined vertex (Renderer::calibrateDarkness), read once per invocation
// (receiverThreshold).
#define DAO_OCCLUSION_DARKNESS 16
#define DAO_OCCLUSION_BINDINGS 17
#define DAO_CARRY_RESULTS 0
#define DAO_CARRY_CARRIED 1
#define DAO_CARRY_RANGES 2
#define DAO_CARRY_SOURCES 3
#define DAO_CARRY_WEIGHTS 4
#define DAO_CARRY_REFINE_LIST 5
#define DAO_CARRY_RESULT_TEXELS 6  // the results again, as a texel view to read the receivers' from
#define DAO_CARRY_EVALUATIONS 7    // the walks' evaluation words per vertex (texel view), for the refine keys
#define DAO_CARRY_REFINE_KEYS 8    // per refine list entry: its parents' evaluations, summed (OrderPass)
#define DAO_CARRY_BINDINGS 9
#define DAO_ORDER_LEAVES 0       // the coarse receivers' leaves, ascending (as the hierarchy lists them)
#define DAO_ORDER_VERTICES 1     // the vertex of each
#define DAO_ORDER_EVALUATIONS 2  // the last frame's evaluation words, per vertex
#define DAO_ORDER_ORDERED 3      // the leaves, ordered: what the occlusion pass reads (DAO_OCCLUSION_RECEIVER_LEAVES)
#define DAO_ORDER_REFINE_LIST 4  // the refine list (count, then vertex and weight per entry), ordered in place
#define DAO_ORDER_REFINE_KEYS 5  // its entries' keys (DAO_CARRY_REFINE_KEYS)
#define DAO_ORDER_BINDINGS 6
#define DAO_SHADE_SURFACE 0
#define DAO_SHADE_POSITIONS 1
#define DAO_SHADE_DISKS 2
#define DAO_SHADE_OCCLUSION 3
#define DAO_SHADE_CLUSTERS 4
#define DAO_SHADE_INDIRECT 5
#define DAO_SHADE_BINDINGS 6
#define DAO_SHADE_TEXTURE_SET 1  // set 1, binding 0: the draw's base colour texture
#define DAO_ROOFLINE_DISKS 0
#define DAO_ROOFLINE_SUMS 1
#define DAO_ROOFLINE_BINDINGS 2
#define DAO_DEPTH_MAP_POSITIONS 0
#define DAO_DEPTH_MAP_VIEWS 1
#define DAO_DEPTH_MAP_BINDINGS 2
#define DAO_DEPTH_VISIBILITY_DISKS 0
#define DAO_DEPTH_VISIBILITY_DEPTHS 1
#define DAO_DEPTH_VISIBILITY_VIEWS 2
#define DAO_DEPTH_VISIBILITY_SUMS 3
#define DAO_DEPTH_VISIBILITY_FINAL 4
#define DAO_DEPTH_VISIBILITY_BINDINGS 5

// Emitter kernels (docs/ARCHITECTURE.md) and which face of an emitter casts shadow.
#define DAO_KERNEL_FORMFACTOR 0u
#define DAO_KERNEL_BUNNELL 1u
#define DAO_FACING_FRONT 0u  // the emitter's front faces the receiver (Hoberock): cos_e = -n_e . v
#define DAO_FACING_BACK 1u   // the receiver sees the emitter's back (Bunnell): cos_e = n_e . v
#define DAO_FACING_BOTH 2u   // either face: |n_e . v| (one-layer sheets)
#define DAO_FACING_AUTO 3u   // per emitter: BACK on closed surfaces, BOTH on open sheets (dao's default)

// DiskNode.links.w: bit 31 marks a node made of open-sheet disks (DAO_FACING_AUTO casts from both
// faces); bit 30 a leaf whose disk lies inside another closed body (buriedVertices in geometry.h),
// which the refit gives no area, so that it casts nothing; the low 30 bits are a leaf's refined vertex.
#define DAO_OPEN_SHEET_BIT 0x80000000u
#define DAO_BURIED_BIT 0x40000000u
// Set in a receiver's evaluation count when its walk ended early: it ran OcclusionPush's
// iterationLimit loop iterations, or the device stopped it (llvmpipe: 65,535 iterations).
#define DAO_WALK_CUT_SHORT 0x80000000u
#define DAO_VERTEX_MASK 0x3FFFFFFFu

#define DAO_PI 3.14159265358979f

// One control-cage vertex in the bind pose. joints index the scene-wide joint palette (each
// instance's joints are offset by its palette base), weights sum to 1.
struct CageVertex {
    vec4 restPosition;  // xyz, w = 1
    uvec4 joints;
    vec4 weights;
};

// Influences of one cage vertex beyond the four of CageVertex (JOINTS_1/WEIGHTS_1, ...):
// influences[begin .. begin + count), each a joint of the scene palette and its weight.
struct InfluenceRange {
    uint begin;
    uint count;
};

struct Influence {
    uint joint;
    float weight;
};

// Morph targets of one cage vertex: morphDeltas[begin .. begin + count), its non-zero
// displacements, each with its scene-wide target (the index into the frame's morph weights).
struct MorphRange {
    uint begin;
    uint count;
};

struct MorphDelta {
    vec3 delta;
    uint target;
};

// Refined vertex i = sum over k in [begin, begin + count) of stencilWeights[k] * cage[stencilSources[k]].
struct StencilRange {
    uint begin;
    uint count;
};

// Faces adjacent to a refined vertex: adjacentFaces[begin .. begin + count).
struct AdjacencyRange {
    uint begin;
    uint count;
};

// A disk of Bunnell's method: one per refined vertex, rebuilt from the deformed surface each frame.
// area = sum over adjacent faces of faceArea / faceVertexCount.
struct Disk {
    vec4 positionArea;  // xyz position, w area
    vec4 normal;        // xyz unit normal (area-weighted face normals), w reach: the largest distance
                        // from the vertex to a corner of the near polygons it owns
                        // (Refinement::ownedPolygons; 0 when it owns none)
};

// A node of the disk hierarchy: leaves (one per disk) first, then each level of clusters. The
// children of a cluster are contiguous. Read the links through the accessors below: the first
// child (DAO_NO_NODE for a leaf), the next node of a stackless walk (the next sibling, else the
// parent's next; DAO_NO_NODE ends the walk), the child count, and a leaf's refined vertex with the
// node's flags (DAO_OPEN_SHEET_BIT, DAO_BURIED_BIT).
// A walk's step in pass 1 reads the first three vec4 (three texels), pass 2 the fourth too.
struct DiskNode {
    vec4 positionArea;   // xyz area-weighted position, w area
    vec4 normalRadius;   // xyz area-weighted unit normal, w the radius of a sphere about
                         // positionArea.xyz holding every disk centre and near polygon of the
                         // subtree (refit; a leaf: its disk's reach)
    uvec4 links;         // (first child, next, child count, vertex | flags)
    vec4 accessibility;  // x pass-1 accessibility (refitAccessibility, for pass 2), yzw the moments
                         // of the subtree's leaf normals (packNormalMoments, refit)
};

DAO_FN uint nodeFirstChild(uvec4 links) { return links.x; }
DAO_FN uint nodeNext(uvec4 links) { return links.y; }
DAO_FN uint nodeChildCount(uvec4 links) { return links.z; }
DAO_FN bool nodeIsLeaf(uvec4 links) { return links.x == DAO_NO_NODE; }
DAO_FN uint nodeVertex(uvec4 links) { return links.w & DAO_VERTEX_MASK; }  // a leaf's refined vertex
DAO_FN bool nodeIsBuried(uvec4 links) { return (links.w & DAO_BURIED_BIT) != 0u; }

// Partial sums of one receiver between brute-force chunks.
struct BruteState {
    vec4 bentShadow;   // xyz bent normal sum, w shadow
    uvec4 countFlags;  // x evaluations, y 1 when a chunk was cut short
    vec4 farCells[16];  // DAO_CELL_VECTORS coverage cells, or the DAO_BINS = 16 bins in the first 4
    vec4 nearCells[16];
};

// A point the raster pass draws: a refined vertex with one of its face-varying surface values
// (a vertex on a UV seam has one point per side). Static: built once at load.
struct SurfacePoint {
    uint vertex;  // refined vertex (position, disk normal, occlusion)
    uint unused;
    vec2 uv;      // TEXCOORD of the base colour texture
    vec4 color;   // linear base colour: baseColorFactor x COLOR_0
};

// Per receiver (refined vertex): xyz bent normal, w accessibility.
struct Occlusion {
    vec4 bentAccessibility;
};

struct SkinPush {
    uint vertexCount;
};

struct StencilPush {
    uint refinedCount;
};

struct DisksPush {
    uint vertexCount;
};

// Refit of one level of the hierarchy (nodes first .. first + count). mode 0: geometry (level 0
// copies the disks into the leaves); mode 1: pass-1 accessibility (level 0 copies it from the
// receivers); mode 2 (DAO_REFIT_RADIANCE_MODE): the light each disk reflects (level 0:
// reflectedLight of its vertex, with the last gather's indirect light when bounce > 1; clusters:
// the area-weighted mean).
#define DAO_REFIT_RADIANCE_MODE 2u
struct RefitPush {
    uint first;
    uint count;
    uint level;
    uint mode;
    uint bounce;  // mode 2: 1 = direct light only, 2 = also the indirect light gathered before
};

// The lighting dao shades with (shade.frag) and that the disks reflect (indirect light): a
// sky/ground environment, linear in the bent normal's y and scaled by accessibility, and a key
// light without shadow map, which accessibility darkens partly so that contact still reads. Units:
// irradiance relative to the open sky's (0.62, 0.70, 0.85) at the zenith.
DAO_FN vec3 keyLightDirection() { return normalize(vec3(0.4f, 1.0f, 0.6f)); }
DAO_FN vec3 environmentIrradiance(float bentY) {
    return vec3(0.32f, 0.29f, 0.26f) + (vec3(0.62f, 0.70f, 0.85f) - vec3(0.32f, 0.29f, 0.26f)) * (0.5f * bentY + 0.5f);
}
// The key light at a surface whose normal makes lightCosine with it, times its visibility (dao has
// no shadow map: directIrradiance passes 0.35 + 0.65 accessibility; the ray-traced reference a
// shadow ray's 0 or 1).
DAO_FN vec3 keyIrradiance(float lightCosine, float visibility) {
    return (0.35f * max(lightCosine, 0.0f) * visibility) * vec3(1.0f, 0.96f, 0.90f);
}
DAO_FN vec3 directIrradiance(float accessibility, float bentY, float lightCosine) {
    return accessibility * environmentIrradiance(bentY) + keyIrradiance(lightCosine, 0.35f + 0.65f * accessibility);
}

// The light a disk reflects (radiant exitance in the same units): its albedo times what reaches it,
// the direct light and, from the second bounce on, the indirect light gathered before.
DAO_FN vec3 reflectedLight(vec3 albedo, float accessibility, float bentY, float lightCosine, vec3 indirect) {
    return albedo * (directIrradiance(accessibility, bentY, lightCosine) + indirect);
}

// The indirect light's gather pass (OcclusionPass's gather pipeline): the walk of pass 1, where each emitter's
// shadow s (its form factor) brings s times the light it reflects (the radiance buffer, refitted).
// The sum is scaled by the shadow the direction bins resolve over the plain sum of s, so that
// stacked emitters, which the bins clamp, do not add their light twice either.
#define DAO_PASS_GATHER 3u

struct OcclusionPush {
    uint receiverCount;
    uint root;        // first node of the walk
    uint leafCount;   // for brute force: every leaf is an emitter
    uint kernel;
    uint facing;
    uint passes;      // 1: pass 1 also writes the final result
    float threshold;  // tau: a cluster with d^2 > tau * area stands in for its subtree
    float blend;      // final = blend * pass2 + (1 - blend) * pass1
    float nearField;  // a leaf with d^2 < nearField * area casts through its exact faces (0: never)
    uint directional; // 1: clamp the shadow per direction bin to the bin's share of the hemisphere
    uint emitterBegin;  // brute force: this dispatch sums emitters [emitterBegin, emitterEnd)
    uint emitterEnd;
    uint chunkFlags;    // brute force: DAO_CHUNK_FIRST starts the sums, DAO_CHUNK_LAST finishes them
    uint listed;        // receiver of invocation i: 0 leaf i; 1 leaf receiverLeaves[i] (coarse receivers);
                        // 2 vertex refineVertices[i] of the carry's refine list (DAO_RECEIVERS_REFINED)
    float lodBand;      // smooth level of detail: lodWeight's band (0: hard switches)
    uint iterationLimit;  // loop iterations a receiver's walk may run (OcclusionSettings::iterationLimit)
    uint horizonCull;   // 1: skip subtrees below the receiver's horizon (nodeBelowHorizon)
    float horizonScale; // clusterLimit's lowest scale for a cluster low over the horizon (1: none)
    float edgeScale;    // clusterLimit's lowest scale for a cluster seen edge-on (1: none)
    uint clusterNormals;  // DAO_CLUSTER_NORMALS_*: what a cluster's leaf normals say in the walk
    float cellFootprint;  // the least side of a shadow's footprint in the coverage cells (cellFootprint)
    float darkThreshold;  // tau for receivers dark over the clip (receiverThreshold; 0: tau everywhere)
    float darkFrom;       // receiverThreshold's ramp over the clip's darkness: from `threshold` at darkFrom
    float darkTo;         // to darkThreshold at darkTo
};

// dao-bench --roofline's minimal disk-sum kernels (shaders/roofline.glsl).
struct RooflinePush {
    uint receiverCount;
    uint emitterCount;
};

// Carry of the receivers' results to the other refined vertices (ReceiverCarry in geometry.h).
struct CarryPush {
    uint carriedCount;
    uint collect;     // 1: list the carried vertices whose carrySpread reaches about tolerance
    float tolerance;  // carryTolerance() in occlusion.h
    uint plain;       // 1: the results are plain vectors (indirect light): the weighted sum, as it is
};

// Receiver order (shaders/order.comp): the `count` coarse receivers' leaves, sorted within each
// block of DAO_GROUP_SIZE by the evaluations of their last walks when `sort` is 1 (else kept as
// they are); or (refine 1) the refine list's entries, at most `count`, by their keys.
struct OrderPush {
    uint count;
    uint sort;
    uint refine;
};

#define DAO_RECEIVERS_LEAVES 0u
#define DAO_RECEIVERS_LISTED 1u
#define DAO_RECEIVERS_REFINED 2u

// Brute force runs as several dispatches of DAO_BRUTE_CHUNK emitters, carrying each receiver's
// partial sums in a BruteState, so that no invocation loops more than llvmpipe allows.
#define DAO_CHUNK_FIRST 1u
#define DAO_CHUNK_LAST 2u
#define DAO_BRUTE_CHUNK 8192u

// Direction bins of a receiver's hemisphere: DAO_BIN_RINGS rings of equal cosine-weighted measure
// (sin^2 of the polar angle in equal steps) times DAO_BIN_SECTORS azimuth sectors, each holding
// 1 / DAO_BINS of the cosine-weighted hemisphere; a shadow is shared between neighbouring bins
// (binWeights). Occluders behind one another fall in the same
// bin, and a bin can never be more than fully shadowed, which removes most of pass 1's double
// shadowing by layered occluders (a ball in a bowl on a floor) without pass 2's over-lightening.
#define DAO_BIN_RINGS 2u
#define DAO_BIN_SECTORS 8u
#define DAO_BINS 16

// Shadow that emitter e (position pe, unit normal ne, area ae) casts on receiver r (position pr,
// unit normal nr). Returns (v, S): v the unit vector from the receiver towards the emitter, S the
// kernel's occlusion. Written once for GLSL and C++, so the CPU reference runs the same math.
// softening: the term added to pi d^2 in the form factor's denominator. A disk's own area ae makes
// the kernel exact on the axis of a lone disk (R^2 / (d^2 + R^2)); emitterShadow passes that.
// The kernel of an emitter at squared distance d2 with cosines cosE (its own, by its face
// convention) and cosR (the receiver's).
DAO_FN float kernelShadow(float d2, float cosE, float cosR, float ae, float softening, uint kernel) {
    float s;
    if (kernel == DAO_KERNEL_FORMFACTOR) {
        // (at most 1, the whole hemisphere: a cluster without softening could exceed it under a
        // small tau)
        s = min(ae * clamp(cosE, 0.0f, 1.0f) * clamp(cosR, 0.0f, 1.0f) / (DAO_PI * d2 + softening), 1.0f);
    } else {
        s = (1.0f - inversesqrt(1.0f + ae / (DAO_PI * d2))) * clamp(cosE, 0.0f, 1.0f) * clamp(4.0f * cosR, 0.0f, 1.0f);
    }
    return s;
}

// An emitter's own cosine towards the receiver (v: from the receiver to it) by its face convention.
DAO_FN float facingCosine(vec3 ne, vec3 v, uint facing) {
    return facing == DAO_FACING_FRONT ? -dot(ne, v) : facing == DAO_FACING_BACK ? dot(ne, v) : abs(dot(ne, v));
}

DAO_FN vec4 softenedShadow(vec3 pr, vec3 nr, vec3 pe, vec3 ne, float ae, float softening, uint kernel, uint facing) {
    vec3 d = pe - pr;
    float d2 = dot(d, d);
    if (d2 <= 1e-30f) return vec4(0.0f);
    vec3 v = d * inversesqrt(d2);
    return vec4(v, kernelShadow(d2, facingCosine(ne, v, facing), dot(nr, v), ae, softening, kernel));
}

DAO_FN vec4 emitterShadow(vec3 pr, vec3 nr, vec3 pe, vec3 ne, float ae, uint kernel, uint facing) {
    return softenedShadow(pr, nr, pe, ne, ae, ae, kernel, facing);
}

#ifdef __cplusplus
#define DAO_INOUT(T) T&
#else
#define DAO_INOUT(T) inout T
#endif

// Lambert's term of one edge (a, b) of a polygon seen from the origin, projected on n: the signed
// angle of the edge times the cosine of its plane's normal. The angle as atan(|a x b|, a . b),
// which needs no normalisation (both grow with |a| |b|): acos of a dot product near 1 would lose
// half the digits. An edge along a line through the origin (sin < 1e-12) adds 0.
DAO_FN float lambertEdge(vec3 n, vec3 a, vec3 b) {
    vec3 g = cross(a, b);
    float s2 = dot(g, g);
    // (s2 below the smallest normal float: |a x b| < 1e-19, as good as a corner.)
    bool crossed = s2 > max(1e-24f * dot(a, a) * dot(b, b), 1.17549435e-38f);
    float inverse = inversesqrt(max(s2, 1.17549435e-38f));
    return crossed ? atan(s2 * inverse, dot(a, b)) * dot(n, g) * inverse : 0.0f;
}

// A polygon clipped to a receiver's hemisphere, summed one edge at a time (no array: on llvmpipe
// a dynamically indexed local array goes through memory lane by lane). Each edge of the polygon
// adds the Lambert term of its part above the tangent plane; the points where the boundary goes
// below (exits) and comes back (entries) are kept, and the horizon edges that join each exit to
// the next entry are added at the end (closeClippedPolygon). A triangle or quad crosses the plane
// at most 4 times, so there are at most 2 horizon edges: 4 + 2 Lambert terms per polygon, with
// no branch around them (a GPU runs both sides of a branch anyway, and llvmpipe always does).
struct ClippedPolygon {
    vec3 middle;      // sum of the clipped polygon's vertices
    float sum;        // Lambert's sum over its edges so far
    uint count;       // its vertices so far
    uint corner;      // 1: a vertex sits on the receiver
    vec3 exit0, exit1;    // the first and second exits, in boundary order
    vec3 entry0, entry1;  // the first and second entries
    uint exits, entries;  // how many of each so far (0 to 2)
    uint entryFirst;      // 1: the boundary's first crossing was an entry
};

// One edge (a, b) of the polygon, relative to the receiver, against the tangent plane of n
// (Sutherland-Hodgman's vertices: a when it is above, the crossing point when the edge crosses).
DAO_FN void clipEdge(DAO_INOUT(ClippedPolygon) c, vec3 n, vec3 a, vec3 b) {
    float da = dot(n, a);
    float db = dot(n, b);
    bool aAbove = da >= 0.0f, bAbove = db >= 0.0f;
    vec3 x = aAbove != bAbove ? a + (da / (da - db)) * (b - a) : a;  // the crossing point
    if (aAbove && dot(a, a) <= 1e-24f) c.corner = 1u;
    if (aAbove != bAbove && dot(x, x) <= 1e-24f) c.corner = 1u;
    c.middle += (aAbove ? a : vec3(0.0f)) + (aAbove != bAbove ? x : vec3(0.0f));
    c.count += (aAbove ? 1u : 0u) + (aAbove != bAbove ? 1u : 0u);
    // The edge's part above the plane: a or the crossing point, to b or the crossing point.
    c.sum += aAbove || bAbove ? lambertEdge(n, aAbove ? a : x, bAbove ? b : x) : 0.0f;
    bool exit = aAbove && !bAbove, entry = !aAbove && bAbove;
    if (entry && c.exits == 0u && c.entries == 0u) c.entryFirst = 1u;
    if (exit) {
        if (c.exits == 0u) c.exit0 = x; else c.exit1 = x;
        c.exits++;
    }
    if (entry) {
        if (c.entries == 0u) c.entry0 = x; else c.entry1 = x;
        c.entries++;
    }
}

// The horizon edges: each exit to the next entry around the boundary (exits and entries
// alternate). When the boundary starts below the plane, the first entry comes before the first
// exit and closes the last exit's edge around the end.
DAO_FN void closeClippedPolygon(DAO_INOUT(ClippedPolygon) c, vec3 n) {
    bool two = c.exits == 2u;
    vec3 after0 = c.entryFirst != 0u && two ? c.entry1 : c.entry0;
    vec3 after1 = c.entryFirst != 0u ? c.entry0 : c.entry1;
    c.sum += c.exits != 0u ? lambertEdge(n, c.exit0, after0) : 0.0f;
    c.sum += two ? lambertEdge(n, c.exit1, after1) : 0.0f;
}

// Whether polygon q[0 .. count) turns the face chosen by `facing` to the receiver at p.
DAO_FN bool polygonFacesReceiver(vec3 p, vec3 q[4], uint count, uint facing) {
    vec3 faceNormal = count == 3u ? cross(q[1] - q[0], q[2] - q[0]) : cross(q[2] - q[0], q[3] - q[1]);
    vec3 center = count == 3u ? (q[0] + q[1] + q[2]) / 3.0f : 0.25f * (q[0] + q[1] + q[2] + q[3]);
    float side = dot(faceNormal, p - center);  // > 0: the receiver is in front of the polygon
    if (facing == DAO_FACING_FRONT && side <= 0.0f) return false;
    if (facing == DAO_FACING_BACK && side >= 0.0f) return false;
    return true;
}

// A cheap test that polygonShadow's first steps make: false when the polygon turns the other face
// to the receiver or lies wholly below its tangent plane (no corner at or above it), where
// polygonShadow returns exactly 0. Most near polygons are such (about four in five on CesiumMan:
// the receiver's own surface curving away), so the shader tests every near polygon first and
// evaluates only those that may cast (nearFaces in occlusion.comp).
DAO_FN bool polygonMayCast(vec3 p, vec3 n, vec3 q[4], uint count, uint facing) {
    bool above = dot(n, q[0] - p) >= 0.0f || dot(n, q[1] - p) >= 0.0f || dot(n, q[2] - p) >= 0.0f ||
                 (count == 4u && dot(n, q[3] - p) >= 0.0f);
    return above && polygonFacesReceiver(p, q, count, facing);
}

// Form factor from a receiver point (p, unit normal n) to the polygon q[0 .. count) (count 3 or
// 4), clipped to the receiver's upper hemisphere (Lambert's formula): the exact cosine-weighted
// share of the hemisphere the polygon covers. Only polygons whose chosen face (see `facing`) is
// turned to the receiver count. Returns (unit vector towards the clipped polygon, F). Used in the
// near field, where a disk is a poor stand-in for the surface it samples. A clipped triangle has at
// most 4 vertices, a non-planar quad whose corners alternate above and below the plane 6.
DAO_FN vec4 polygonShadow(vec3 p, vec3 n, vec3 q[4], uint count, uint facing) {
    if (!polygonFacesReceiver(p, q, count, facing)) return vec4(0.0f);
    ClippedPolygon c;
    c.middle = vec3(0.0f);
    c.sum = 0.0f;
    c.count = 0u;
    c.corner = 0u;
    c.exit0 = vec3(0.0f);
    c.exit1 = vec3(0.0f);
    c.entry0 = vec3(0.0f);
    c.entry1 = vec3(0.0f);
    c.exits = 0u;
    c.entries = 0u;
    c.entryFirst = 0u;
    clipEdge(c, n, q[0] - p, q[1] - p);
    clipEdge(c, n, q[1] - p, q[2] - p);
    clipEdge(c, n, q[2] - p, (count == 3u ? q[0] : q[3]) - p);
    if (count == 4u) clipEdge(c, n, q[3] - p, q[0] - p);
    if (c.count < 3u || c.corner != 0u) return vec4(0.0f);
    closeClippedPolygon(c, n);
    float ml = length(c.middle);
    return vec4(ml > 0.0f ? c.middle / ml : n, min(abs(c.sum) / (2.0f * DAO_PI), 1.0f));
}

// A unit tangent of the unit normal n: a fixed, odd axis projected on the tangent plane. It turns
// continuously with n everywhere except where n is (anti)parallel to the axis (a frame such as
// Duff et al.'s flips along a whole great circle of normals). It does not turn with the surface,
// so the bins take frameTangent (below) and use it only where that has no direction.
DAO_FN vec3 tangentOf(vec3 n) {
    vec3 a = vec3(0.26726124f, 0.53452248f, 0.80178373f);  // (1, 2, 3) / sqrt(14)
    vec3 t = a - dot(a, n) * n;
    float l2 = dot(t, t);
    if (l2 < 1e-8f) {  // n along the axis
        t = vec3(1.0f, 0.0f, 0.0f) - n.x * n;
        l2 = dot(t, t);
    }
    return t * inversesqrt(l2);
}

DAO_FN vec3 bitangentOf(vec3 n) { return cross(n, tangentOf(n)); }

// The first axis of a receiver's bins and coverage cells: the direction to its frame neighbour
// (Refinement::frameNeighbors, a corner of one of its faces) in the tangent plane of n, with
// `toNeighbor` = the neighbour's position - the receiver's; the second axis is cross(n, t). The
// bins then turn with the surface: a part that moves rigidly keeps each shadow in the same bin,
// where tangentOf's fixed world axis turned the bins under the shadows, and the bins that clamp
// changed (Bins.TheFrameTurnsWithTheSurface). tangentOf(n) where the neighbour lies (nearly)
// along n, or is the receiver itself (a vertex without faces).
DAO_FN vec3 frameTangent(vec3 n, vec3 toNeighbor) {
    vec3 t = toNeighbor - dot(toNeighbor, n) * n;
    float l2 = dot(t, t);
    return l2 > 1e-6f * dot(toNeighbor, toNeighbor) && l2 > 0.0f ? t * inversesqrt(l2) : tangentOf(n);
}

// The share of each direction bin in unit vector v, seen in the hemisphere of n (tangent frame t,
// b): a partition of unity that changes continuously with v, so an emitter crossing a bin
// boundary moves its shadow over gradually. Azimuth: tent weights over the DAO_BIN_SECTORS sectors
// (centred on each sector, from a pseudo-angle: quadrant by signs, 2y / (x + y) within it, no
// trigonometry), blended towards uniform within about 17 degrees of n where azimuth means nothing.
// Polar: tent weights over the two rings in sin^2 (`outer` is ring 1's share). Bin ring * 8 + k
// gets lo[k] (k < 4) or hi[k - 4], times the ring's share.
DAO_FN void binWeights(vec3 t, vec3 b, vec3 n, vec3 v, DAO_INOUT(vec4) lo, DAO_INOUT(vec4) hi, DAO_INOUT(float) outer) {
    float c = clamp(dot(n, v), 0.0f, 1.0f);
    float s2 = 1.0f - c * c;
    outer = clamp(3.3333333f * s2 - 1.1666667f, 0.0f, 1.0f);
    float x = dot(t, v);
    float y = dot(b, v);
    float base = 0.0f;
    if (y < 0.0f) {  // lower half: turn by 180 degrees
        base = 4.0f;
        x = -x;
        y = -y;
    }
    if (x < 0.0f) {  // second quadrant: turn by -90 degrees
        base += 2.0f;
        float turned = y;
        y = -x;
        x = turned;
    }
    float sum = x + y;
    float u = base + (sum > 0.0f ? 2.0f * y / sum : 0.0f) + 7.5f;  // in [7.5, 15.5]: sector centres at k + 8
    float first = floor(u);  // the sector centre below u, and the one above it, around the circle
    float f = clamp(2.0f * (u - first) - 0.5f, 0.0f, 1.0f);  // hard across the middle half of a sector
    first = first >= 8.0f ? first - 8.0f : first;
    float second = first == 7.0f ? 0.0f : first + 1.0f;
    float spread = clamp(s2 / 0.09f, 0.0f, 1.0f);
    float even = (1.0f - spread) / float(DAO_BIN_SECTORS);
    float wFirst = spread * (1.0f - f), wSecond = spread * f;
    vec4 kLo = vec4(0.0f, 1.0f, 2.0f, 3.0f), kHi = vec4(4.0f, 5.0f, 6.0f, 7.0f);
    lo = vec4(even) + wFirst * vec4(equal(kLo, vec4(first))) + wSecond * vec4(equal(kLo, vec4(second)));
    hi = vec4(even) + wFirst * vec4(equal(kHi, vec4(first))) + wSecond * vec4(equal(kHi, vec4(second)));
}

// The near-field leaves a receiver's walk meets are listed, and their faces cast after the walk
// (shaders/occlusion.comp says why; the CPU reference lists them the same way). The list holds
// blocks of 32 node indices with a bit mask each, in the order met: the walk meets siblings one
// after another and siblings are contiguous, so a block usually holds several. A leaf that would
// open block DAO_NEAR_BLOCKS + 1 casts through its disk instead.
#define DAO_NEAR_BLOCKS 32u

// The most near polygons (Refinement::ownedPolygons) the occlusion pass indexes: its cast list
// (nearFaces in occlusion.comp) packs a polygon's index in 30 bits and its facing in the other 2.
#define DAO_NEAR_POLYGON_LIMIT 0x40000000u

// Refinement::ownedPolygons: a quad joined from two triangles (buildNearPolygons), corners
// (a, w, b, c) for the triangles (a, b, c) and (a, w, b), carries this bit in w.
#define DAO_JOINED_QUAD_BIT 0x80000000u

// Corner k of near polygon f without the flag (DAO_NO_VERTEX stays).
DAO_FN uint nearCorner(uvec4 f, uint k) {
    uint c = k == 0u ? f.x : k == 1u ? f.y : k == 2u ? f.z : f.w;
    return c == DAO_NO_VERTEX ? c : c & ~DAO_JOINED_QUAD_BIT;
}

// What near polygon f casts on the receiver at vertex `receiver`: its corners (w = DAO_NO_VERTEX
// for a triangle), or x = DAO_NO_VERTEX for nothing when the receiver is a corner of it: a face
// never shadows its own corners. A joined quad whose receiver is a corner of one of its two
// triangles only casts the other, as the two triangles apart would.
DAO_FN uvec4 castPolygon(uvec4 f, uint receiver) {
    bool joined = f.w != DAO_NO_VERTEX && (f.w & DAO_JOINED_QUAD_BIT) != 0u;
    uint w = nearCorner(f, 3u);
    if (joined && receiver == f.y) return uvec4(f.x, f.z, w, DAO_NO_VERTEX);
    if (joined && receiver == w) return uvec4(f.x, f.y, f.z, DAO_NO_VERTEX);
    if (f.x == receiver || f.y == receiver || f.z == receiver || w == receiver) return uvec4(DAO_NO_VERTEX);
    return uvec4(f.x, f.y, f.z, w);
}

DAO_FN bool isJoinedQuad(uvec4 f) { return f.w != DAO_NO_VERTEX && (f.w & DAO_JOINED_QUAD_BIT) != 0u; }

// A joined quad (q0, q1, q2, q3) = (a, w, b, c) faces the receiver at p triangle by triangle, as
// its triangles (a, b, c) and (a, w, b) would: Lambert's sum over the quad is theirs when both
// cast and are seen from the same side (the quad's own mean plane would misjudge a receiver near
// a fold). Returns what to cast: 4, the quad, with `facing` set to DAO_FACING_BOTH since the side
// is settled; 3, one triangle, moved to q0..q2; 0, nothing. On an open sheet (DAO_FACING_BOTH)
// seen from inside the fold, where the triangles face the receiver from opposite sides, only
// (a, b, c) casts.
DAO_FN uint joinedQuadCorners(vec3 p, DAO_INOUT(vec3) q0, DAO_INOUT(vec3) q1, DAO_INOUT(vec3) q2, DAO_INOUT(vec3) q3,
                              DAO_INOUT(uint) facing) {
    float s1 = dot(cross(q2 - q0, q3 - q0), p - q0);  // > 0: p in front of (a, b, c)
    float s2 = dot(cross(q1 - q0, q2 - q0), p - q0);  // and of (a, w, b)
    bool cast1 = facing == DAO_FACING_FRONT ? s1 > 0.0f : facing == DAO_FACING_BACK ? s1 < 0.0f : s1 != 0.0f;
    bool cast2 = facing == DAO_FACING_FRONT ? s2 > 0.0f : facing == DAO_FACING_BACK ? s2 < 0.0f : s2 != 0.0f;
    if (cast1 && cast2 && (s1 > 0.0f) == (s2 > 0.0f)) {
        facing = DAO_FACING_BOTH;
        return 4u;
    }
    if (cast1) {
        q1 = q2;
        q2 = q3;
        return 3u;
    }
    return cast2 ? 3u : 0u;
}

// The face convention an emitter node casts with under the chosen setting.
DAO_FN uint emitterFacing(uint facing, uvec4 links) {
    if (facing != DAO_FACING_AUTO) return facing;
    return (links.w & DAO_OPEN_SHEET_BIT) != 0u ? DAO_FACING_BOTH : DAO_FACING_BACK;
}

// Smooth level of detail (after Hoberock & Jia, GPU Gems 3 ch. 12): the weight of the coarse
// stand-in (a cluster against its children at limit = tau * A, a leaf's disk against its faces at
// limit = K * A) as a function of d^2. 0 below limit * (1 - band), 1 above limit * (1 + band), a
// linear ramp between; band 0 is the hard switch (1 when d^2 > limit). Where parts move against
// each other a band is crossed within a frame or two, and the frame-to-frame change it adds follows
// the ramp's steepest slope: a straight ramp has the least any blend across the band can have
// (a smoothstep's middle is 1.5 times as steep). Measured: CesiumMan's popping p99.9 0.0078 ->
// 0.0076 at t = 1 (max 0.023 -> 0.015), 0.0124 -> 0.0110 at t = 0.5, the same accuracy
// (docs/PERFORMANCE.md, session 21). The carry's refine weight uses it too (refineWeight).
DAO_FN float lodWeight(float d2, float limit, float band) {
    if (band <= 0.0f || limit <= 0.0f || limit > 1e37f) return d2 > limit ? 1.0f : 0.0f;
    return clamp((d2 - limit * (1.0f - band)) / (2.0f * band * limit), 0.0f, 1.0f);
}

// ---- A cluster's leaf normals (refit, the walk) ----
// A cluster's disk has one normal, the mean of its leaves' unit normals normalised. A curved
// cluster (a patch wrapped round a limb) still has leaves that face a receiver which sees its disk
// edge-on. The refit keeps more of its leaves' normals n_i: their area-weighted mean N, at its
// length (1 for a leaf or a flat cluster, less for a curved one), and their covariance
// C = mean(n n^T) - N N^T (trace 1 - |N|^2), as six halves in the node's accessibility.yzw:
// (Cxx, Cyy), (Cxy, Cxz), (Cyz, 1 - |N|). C is stored rather than the second moment because C is
// small where a cluster is nearly flat, where halves keep their relative digits; Czz comes from
// the trace. The walk reads them as raw bits (a uint view), so no float rule can touch them. N's
// direction is the node's normal (normalRadius.xyz): the refit takes it from the same sums, so a
// cluster's normal is its leaves' mean normal, normalised (a child's |N| comes back from its half
// of 1 - |N|, which rounds it by at most (1 - |N|) / 2048: nothing for a flat child).
#define DAO_CLUSTER_NORMALS_MEAN 0u    // a cluster is its disk (mean normal only)
#define DAO_CLUSTER_NORMALS_LIMIT 1u   // the moments say how edge-on a cluster is (clusterLimit)
#define DAO_CLUSTER_NORMALS_SHADOW 2u  // and how much of it faces a receiver (nodeShadow)

struct NormalMoments {
    vec3 mean;         // N, at its length
    vec3 diagonal;     // Cxx, Cyy, Czz
    vec3 offDiagonal;  // Cxy, Cxz, Cyz
};

// A leaf's (or a flat node's) moments: N = n, C = 0.
DAO_FN NormalMoments leafNormalMoments(vec3 n) {
    NormalMoments m;
    m.mean = n;
    m.diagonal = vec3(0.0f);
    m.offDiagonal = vec3(0.0f);
    return m;
}

// The moments packed as the bits of accessibility.yzw.
DAO_FN uvec4 packNormalMoments(NormalMoments m) {
    float deviation = clamp(1.0f - length(m.mean), 0.0f, 1.0f);
    return uvec4(0u, packHalf2x16(vec2(m.diagonal.x, m.diagonal.y)), packHalf2x16(vec2(m.offDiagonal.x, m.offDiagonal.y)),
                 packHalf2x16(vec2(m.offDiagonal.z, deviation)));
}

// The moments of a node from the bits of its accessibility (yzw) and its unit mean normal.
DAO_FN NormalMoments unpackNormalMoments(uvec4 bits, vec3 normal) {
    vec2 a = unpackHalf2x16(bits.y), b = unpackHalf2x16(bits.z), c = unpackHalf2x16(bits.w);
    float size = 1.0f - c.y;
    NormalMoments m;
    m.mean = size * normal;
    m.diagonal = vec3(a.x, a.y, max(c.y * (2.0f - c.y) - a.x - a.y, 0.0f));  // trace 1 - |N|^2
    m.offDiagonal = vec3(b.x, b.y, c.x);
    return m;
}

#ifdef __cplusplus
// C++ nodes: the moments' bits in accessibility.yzw, moved as floats but never computed with.
inline uvec4 normalMomentBits(const DiskNode& e) { return glm::floatBitsToUint(e.accessibility); }
inline NormalMoments normalMoments(const DiskNode& e) { return unpackNormalMoments(normalMomentBits(e), vec3(e.normalRadius)); }
inline void setNormalMoments(DiskNode& e, const NormalMoments& m) {
    const uvec4 bits = packNormalMoments(m);
    e.accessibility = vec4(e.accessibility.x, uintBitsToFloat(bits.y), uintBitsToFloat(bits.z), uintBitsToFloat(bits.w));
}
#endif

// Adds child moments m, of area a, to the sums of a cluster's refit: sum of a N and sum of
// a mean(n n^T) (diagonal, off-diagonal).
DAO_FN void addNormalMoments(DAO_INOUT(NormalMoments) sum, NormalMoments m, float a) {
    sum.mean += a * m.mean;
    sum.diagonal += a * (m.diagonal + m.mean * m.mean);
    sum.offDiagonal += a * (m.offDiagonal + vec3(m.mean.x * m.mean.y, m.mean.x * m.mean.z, m.mean.y * m.mean.z));
}

// The cluster's moments from those sums over its children of total area `area` > 0 (the law of
// total covariance).
DAO_FN NormalMoments finishNormalMoments(NormalMoments sum, float area) {
    NormalMoments m;
    m.mean = sum.mean / area;
    m.diagonal = max(sum.diagonal / area - m.mean * m.mean, vec3(0.0f));
    m.offDiagonal = sum.offDiagonal / area - vec3(m.mean.x * m.mean.y, m.mean.x * m.mean.z, m.mean.y * m.mean.z);
    return m;
}

// The leaves' mean |n_i . v| along unit v, estimated from the moments: sqrt((N . v)^2 + k v^T C v).
// With k = DAO_SPREAD_EXACT (0.8) it is within 1 % for a cylinder seen from its side (exact there:
// 8 / pi^2) and 4 % for a sphere (exact there: 0.75); 1 would be the Cauchy-Schwarz bound, 0 the
// cluster's disk at the length of its mean normal. The walk takes k = DAO_SPREAD_WALK (0.3): a
// cluster then casts between its disk and its leaves, smoothly in v either way. That measured best
// against the rays: brute force is too dark where occluders stack (with the bins, and less so with
// the cells), and a cluster a little lighter than its leaves keeps the hierarchy's cancellation of
// it (docs/PERFORMANCE.md, "Session 19").
#define DAO_SPREAD_EXACT 0.8f
#define DAO_SPREAD_WALK 0.3f
DAO_FN float meanAbsoluteCosine(NormalMoments m, vec3 v, float k) {
    float nv = dot(m.mean, v);
    float cv = dot(v * v, m.diagonal) + 2.0f * (v.x * v.y * m.offDiagonal.x + v.x * v.z * m.offDiagonal.y + v.y * v.z * m.offDiagonal.z);
    return sqrt(nv * nv + k * max(cv, 0.0f));
}

// The leaves' mean cosine towards the receiver under a face convention, from the moments: the
// mean of max(c, 0) for c = n_i . v (BACK) or -n_i . v (FRONT) is (mean |c| + mean c) / 2 (k as
// in meanAbsoluteCosine).
DAO_FN float meanFacingCosine(NormalMoments m, vec3 v, uint facing, float k) {
    float absolute = meanAbsoluteCosine(m, v, k);
    float nv = dot(m.mean, v);
    return facing == DAO_FACING_BOTH ? absolute : 0.5f * (absolute + (facing == DAO_FACING_BACK ? nv : -nv));
}

// ---- The walk's per-emitter step, shared by shaders/occlusion.comp and occlusion_cpu.cpp ----

// Where cluster e, at d = its centre - the receiver's position (d2 = d . d), stands in for its
// subtree, seen from a receiver with normal n: d^2 above this limit. It is tau * area, scaled down
// for a cluster that casts little: a cluster's error is a share of its shadow, and its disk's
// shadow is a share of both cosines (docs/ACCURACY.md, "The cluster limit").
// - Low over the receiver's horizon: times the height of its bounding sphere's top over the
//   tangent plane divided by the distance to its centre, (n . d + r) / |d| (a heuristic: not the
//   top's exact elevation), clamped to [horizonScale, 1].
// - Seen edge-on: times |m . d| / |d| + edgeScale, at most 1 (m: the cluster's mean normal, which
//   says little for a curved cluster; the scale bounds what it can do).
// A scale of 1 or more turns its factor off. The scales never let a cluster stand in from inside
// its bounding sphere (d^2 <= r^2) where tau * area would not. The limit is a continuous function
// of the pose, so lodWeight's blends stay continuous too.
DAO_FN float clusterLimit(DiskNode e, vec3 n, vec3 d, float d2, float threshold, float horizonScale, float edgeScale,
                          uint normals, NormalMoments moments) {
    float inverse = inversesqrt(max(d2, 1e-30f));
    float top = clamp((dot(n, d) + e.normalRadius.w) * inverse, 0.0f, 1.0f);
    float edge = normals == DAO_CLUSTER_NORMALS_MEAN
                     ? abs(dot(vec3(e.normalRadius), d)) * inverse
                     : meanAbsoluteCosine(moments, d * inverse, DAO_SPREAD_WALK);
    float side = min(edge + edgeScale, 1.0f);
    float horizon = horizonScale >= 1.0f ? 1.0f : max(top, horizonScale);
    float plain = threshold * e.positionArea.w;
    float scaled = plain * horizon * (edgeScale >= 1.0f ? 1.0f : side);
    return max(scaled, min(plain, e.normalRadius.w * e.normalRadius.w));
}

// The tau of a receiver whose largest darkness over the clip (1 - its pass-1 accessibility at the
// calibration poses: Renderer::calibrateDarkness) is `darkness`: `threshold` up to darkFrom, then a
// straight ramp to darkThreshold at darkTo (with darkTo == darkFrom a step: darkThreshold above it). Lit
// receivers keep the cheap tau; those that are ever dark, where the hierarchy's error moves most
// from frame to frame, take a higher one (docs/PERFORMANCE.md, session 25). The darkness is one
// value per receiver for the whole clip, so a receiver's tau never changes from frame to frame.
// darkThreshold 0: tau everywhere.
DAO_FN float receiverThreshold(float threshold, float darkThreshold, float darkness, float darkFrom, float darkTo) {
    if (!(darkThreshold > 0.0f)) return threshold;
    float ramp = darkTo > darkFrom ? clamp((darkness - darkFrom) / (darkTo - darkFrom), 0.0f, 1.0f)
                                   : (darkness > darkFrom ? 1.0f : 0.0f);
    return threshold + ramp * (darkThreshold - threshold);
}

// The weight of node e against its children at squared distance d2 (a leaf stands for itself):
// lodWeight at `limit` (clusterLimit). With every blend slot taken (slotsFull), a partial weight
// snaps to the nearer side.
DAO_FN float nodeWeight(DiskNode e, float d2, float limit, float lodBand, bool slotsFull) {
    float w = nodeIsLeaf(e.links) ? 1.0f : lodWeight(d2, limit, lodBand);
    if (slotsFull && w > 0.0f && w < 1.0f) w = w >= 0.5f ? 1.0f : 0.0f;
    return w;
}

// Disk.normal.w: `reach` widened to hold the corners a, b, c, d of one more polygon about vertex p.
DAO_FN float polygonReach(float reach, vec3 p, vec3 a, vec3 b, vec3 c, vec3 d) {
    return max(max(max(reach, length(a - p)), max(length(b - p), length(c - p))), length(d - p));
}

// Horizon culling: node e, at d = its centre - the receiver's position, lies wholly below the
// tangent plane of the receiver's normal n. Every disk centre and near polygon of its subtree is
// then strictly below the plane, so each casts exactly nothing (emitterShadow clamps cos_r at 0,
// polygonShadow clips a polygon below the plane away): the walk skips the subtree without
// evaluating it. The result changes by rounding only, unless the walk's near-field list
// (DAO_NEAR_BLOCKS) or its iteration limit was full without culling: then the room it frees
// lets later near leaves cast through their polygons, or lets a cut-short walk finish. Needs the
// bounds of a refit (refitGeometry, refit.comp mode 0). cull 0 turns it off.
DAO_FN bool nodeBelowHorizon(vec3 n, vec3 d, DiskNode e, uint cull) {
    return cull != 0u && dot(n, d) < -e.normalRadius.w;
}

// The sphere of a cluster about its centre c from its children's (centres ci, radii ri), taken
// child by child: the largest |ci - c| + ri, widened by a relative 1e-5 against rounding (a corner
// left outside by rounding lies within rounding of the plane, where it casts nothing measurable).
DAO_FN float boundsRadius(float radius, vec3 c, vec3 ci, float ri) {
    return max(radius, (length(ci - c) + ri) * 1.00001f);
}

// The weight of a leaf's disk against its exact faces at squared distance d2 (1: the disk alone;
// nearField 0 turns the near field off).
DAO_FN float diskShare(float d2, float area, float nearField, float lodBand) {
    return nearField > 0.0f ? lodWeight(d2, nearField * area, lodBand) : 1.0f;
}

// What an emitter's shadow is multiplied by beside its subtree weight: its own pass-1
// accessibility in pass 2 (Bunnell's second pass), 1 in pass 1.
DAO_FN float passWeight(uint pass, DiskNode e) { return pass == 2u ? e.accessibility.x : 1.0f; }

// The shadow of node e's disk at receiver (p, n): emitterShadow with the node's facing. A cluster
// stands for the sum of its leaves' shadows, each A_i cos cos / (pi d_i^2 + A_i) with A_i small
// against pi d_i^2, so its form factor has no softening term: A cos cos / (pi d^2). (With the
// lone disk's + A, a cluster that stands in from close by, low over the horizon or seen edge-on,
// cast up to a third less than its leaves: docs/ACCURACY.md, "A cluster's kernel".) At the default
// tau a cluster's share stays small (the limit's scales bring d^2 down only where the cosines in
// the share are small too); kernelShadow caps it at 1 for any tau.
DAO_FN vec4 nodeShadow(vec3 p, vec3 n, DiskNode e, uint kernel, uint facing, uint normals, NormalMoments moments) {
    float area = e.positionArea.w;
    bool leaf = nodeIsLeaf(e.links);
    uint f = emitterFacing(facing, e.links);
    vec3 d = vec3(e.positionArea) - p;
    float d2 = dot(d, d);
    if (d2 <= 1e-30f) return vec4(0.0f);
    vec3 v = d * inversesqrt(max(d2, 1e-30f));  // (as clusterLimit has it: the compiler computes the moments' cosine once)
    // With DAO_CLUSTER_NORMALS_SHADOW a cluster casts with its leaves' mean facing cosine
    // (meanFacingCosine, at the walk's weight) for its disk's. One kernel either way: on a GPU (and
    // always on llvmpipe) both sides of a branch would run.
    float cosE = normals == DAO_CLUSTER_NORMALS_SHADOW && !leaf ? meanFacingCosine(moments, v, f, DAO_SPREAD_WALK)
                                                                : facingCosine(vec3(e.normalRadius), v, f);
    return vec4(v, kernelShadow(d2, cosE, dot(n, v), area, leaf ? area : 0.0f, kernel));
}

// The shares of a shadow `amount` from direction v in the 16 bins, as the four bin vectors:
// inner ring bins 0-3 and 4-7, outer ring 8-11 and 12-15 (bin b is component b % 4 of vector b / 4).
DAO_FN void binShares(vec3 t, vec3 b, vec3 n, vec3 v, float amount, DAO_INOUT(vec4) s0, DAO_INOUT(vec4) s1,
                      DAO_INOUT(vec4) s2, DAO_INOUT(vec4) s3) {
    vec4 lo, hi;
    float outer;
    binWeights(t, b, n, v, lo, hi, outer);
    float inner = amount * (1.0f - outer);
    float outerShare = amount * outer;
    s0 = inner * lo;
    s1 = inner * hi;
    s2 = outerShare * lo;
    s3 = outerShare * hi;
}

// Adds four bins' shadow to `shadow`: near faces are the first layer in their bins and always
// count; far shadow fills the rest of a bin up to its share of the hemisphere. Bin by bin, in order.
DAO_FN void addResolvedBins(DAO_INOUT(float) shadow, vec4 nearBins, vec4 farBins) {
    vec4 r = max(nearBins, min(nearBins + farBins, vec4(1.0f / float(DAO_BINS))));
    shadow += r.x;
    shadow += r.y;
    shadow += r.z;
    shadow += r.w;
}

// ---- Coverage cells (OcclusionSettings::coverage; docs/ACCURACY.md, "Coverage cells") ----
// Nusselt's analogue: a direction v of the receiver's hemisphere goes to (v . t, v . b) in the
// unit disk of its tangent plane, where the cosine-weighted measure is area / pi. An 8 x 8 grid of
// squares of side 1/4 over [-1, 1]^2 cuts the disk into cells (the four corner squares lie
// outside). A shadow S is spread over the cells that a square footprint of its own projected
// area (pi S) covers, with the shares of a box filter, so the result moves continuously with v;
// each cell is then clamped to its measure, near faces first. Layers behind one another fall in
// the same cells, tiles side by side in different ones; the 16 bins are too coarse to tell.
// Cell (column i, row j) is component i % 4 of vector 2 j + i / 4.
#define DAO_CELL_ROWS 8
#define DAO_CELL_VECTORS 16

// The shares of the 8 columns (or rows) in a box [a, b] of width w about x, as columns 0-3 and
// 4-7; the parts beyond the grid go to its edge columns. The box clamped to each of the 7 inner
// edges (-0.75 ... 0.75) is where the box's cover of the grid has reached by that edge, so column i
// holds the difference between its two edges (a and b standing for the outer ones): one clamp
// per edge, where a clamped overlap per column took three. Divided by b - a, which they sum to
// (and not by w: rounding x +- w / 2 next to +-1 would miss a narrow box's width by a thousandth).
DAO_FN void cellShares(float x, float w, DAO_INOUT(vec4) lo, DAO_INOUT(vec4) hi) {
    float a = x - 0.5f * w, b = x + 0.5f * w;
    vec4 left = clamp(vec4(-0.75f, -0.5f, -0.25f, 0.0f), a, b);  // edges 1-4
    vec3 right = clamp(vec3(0.25f, 0.5f, 0.75f), a, b);          // edges 5-7
    float inverse = 1.0f / max(b - a, 1e-30f);
    lo = (left - vec4(a, left.x, left.y, left.z)) * inverse;
    hi = (vec4(right, b) - vec4(left.w, right.x, right.y, right.z)) * inverse;
}

// A footprint's side: sqrt(pi S), at least `least` (OcclusionSettings::cellFootprint) and 1e-4 (a
// box narrower than that is a point anyway). A least side of a cell (0.25) spreads a small shadow
// over two cells at most where it would fall in one, so that it moves from cell to cell as
// smoothly as a shadow moves between the soft bins: a cluster whose shadow crosses into a full
// cell fades rather than vanishing within a frame.
DAO_FN float cellFootprint(float amount, float least) {
    float area = max(DAO_PI * amount, 1e-8f);
    return max(sqrt(area), least);
}

// The measure (cosine-weighted share of the hemisphere: the area of the cell inside the unit disk
// over pi) of the four cells of vector k. Rows 3-4, 2-5, 1-6 and 0-7 are alike, and the right half
// of a row mirrors its left half. The 60 cells inside sum to 1 (tests/test_occlusion.cpp).
DAO_FN vec4 cellMeasures(uint k) {
    uint row = k / 2u;
    uint ring = row < 4u ? 3u - row : row - 4u;  // 0: the middle rows
    const float full = 0.019894368f;             // (1/4)^2 / pi
    vec4 left = ring == 0u ? vec4(0.019057486f, full, full, full)
              : ring == 1u ? vec4(0.013825752f, full, full, full)
              : ring == 2u ? vec4(0.003190165f, 0.018698251f, full, full)
                           : vec4(0.0f, 0.003190165f, 0.013825752f, 0.019057486f);
    return (k & 1u) == 0u ? left : vec4(left.w, left.z, left.y, left.x);
}

// Adds four cells' shadow to `shadow`, as addResolvedBins does with the cells' own measures.
DAO_FN void addResolvedCells(DAO_INOUT(float) shadow, vec4 nearCells, vec4 farCells, vec4 measure) {
    vec4 r = max(nearCells, min(nearCells + farCells, measure));
    shadow += r.x;
    shadow += r.y;
    shadow += r.z;
    shadow += r.w;
}

// Coarse receivers: the range of a carried vertex's parents' accessibility, as the carry
// accumulates it from (2, -1, 2, -1): (lo, hi) of the parents it weights (those it lies between:
// ReceiverCarry in engine/include/dao/geometry.h), then (lo, hi) of those listed at weight 0.
DAO_FN vec4 carryRange(vec4 range, float a, float weight) {
    return weight != 0.0f ? vec4(min(range.x, a), max(range.y, a), range.z, range.w)
                          : vec4(range.x, range.y, min(range.z, a), max(range.w, a));
}
// The spread the refine weight reads, from carryRange and the carried value: the range of the
// parents the vertex lies between (how fast accessibility changes along them), plus half of how
// far the farthest of the others lies from the carried value (how much it bends across them).
DAO_FN float carrySpread(vec4 range, float carried) {
    float apart = range.z <= range.w ? max(max(range.w - carried, carried - range.z), 0.0f) : 0.0f;
    return range.y - range.x + 0.5f * apart;
}
// How much of a carried vertex's own result replaces the carried one, from its carrySpread (0 up
// to 0.75 * tolerance, 1 from 1.25 * tolerance), so that a vertex moves smoothly between the two
// as the pose changes. The refine list holds the vertices with a weight > 0, two words each:
// vertex, weight (float bits).
DAO_FN float refineWeight(float spread, float tolerance) { return lodWeight(spread, tolerance, 0.25f); }

// carried + w * (direct - carried), bent normal renormalised.
DAO_FN vec4 mixRefined(vec4 carried, vec4 direct, float w) {
    vec4 m = carried + w * (direct - carried);
    float len = length(vec3(m.x, m.y, m.z));
    return len > 0.0f ? vec4(vec3(m.x, m.y, m.z) / len, m.w) : vec4(direct.x, direct.y, direct.z, m.w);
}

// The refine list is dispatched at its largest size (the carry counts it on the device), and
// llvmpipe hands each of its threads one contiguous share of a dispatch's groups: with the list's
// blocks in the first groups, one thread did all the work while the others ran empty groups. So
// the `blocks` blocks of DAO_GROUP_SIZE listed receivers spread evenly over the `groups` groups
// (blocks <= groups): group g takes block floor(g * blocks / groups) when it is the last group with
// that value, and no block (DAO_NO_VERTEX) otherwise. Every block has one group, in order, and any
// run of k consecutive groups holds k * blocks / groups blocks, rounded either way. From 65,536
// groups on, (group + 1) * blocks could overflow 32 bits, and group g takes block g.
DAO_FN uint spreadBlock(uint group, uint groups, uint blocks) {
    if (groups >= 65536u) return group < blocks ? group : DAO_NO_VERTEX;
    uint block = group * blocks / groups;
    return (group + 1u) * blocks / groups == block ? DAO_NO_VERTEX : block;
}

// Nested partial blends a walk remembers (the subtree weight to restore at each blended cluster's
// next node). A blend deeper than this becomes the hard switch at its middle (weight >= 0.5).
#define DAO_BLEND_DEPTH 4u

// The depth-map baseline (depth_map.vert, depth_visibility.comp): one orthographic view of the
// scene's bounding sphere per direction d, looking along -d from outside. viewProjection maps a
// world point to x, y in [-1, 1] across the map and z in [0, 1], 0 nearest to the viewer.
struct DepthMapView {
    mat4 viewProjection;
    vec4 direction;  // xyz: d, unit, towards the viewer; w: the world size of one texel
};

struct DepthMapPush {
    uint view;  // index into the views
};

// Per vertex over the maps so far: xyz the sum of V max(0, n.d) d (the bent normal's direction),
// w the sum of V max(0, n.d); total.x the sum of max(0, n.d).
struct DepthSum {
    vec4 visible;
    vec4 total;
};

struct DepthVisibilityPush {
    uint vertexCount;
    uint firstView;   // the batch: views firstView .. firstView + viewCount - 1, view firstView + k in map k
                      // of the depths buffer (resolution^2 floats each)
    uint viewCount;
    uint resolution;  // texels along a side of each map
    uint first;       // 1: the first batch (start the sums)
    uint last;        // 1: the last batch (write accessibility and bent normal)
    float normalOffset;  // the test point moves this many texels along its normal
    float slopeBias;     // and may lie this many texels behind the map, times (1 + tan of its angle to d)
};

struct ShadePush {
    mat4 viewProjection;
    vec4 cameraPosition;  // xyz
    vec4 lightDirection;  // xyz unit vector towards the key light
    uint mode;
    uint clusterLevel;    // DAO_MODE_CLUSTERS: colour by the ancestor at this level
    uint vertexCount;     // refined vertices (row length of the cluster table)
    uint indirect;        // 1: add the indirect light (the last gather's result)
};

#ifdef __cplusplus
}  // namespace dao::shader
#endif

#endif  // DAO_SHARED_H
