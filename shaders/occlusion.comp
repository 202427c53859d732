#version 450
// Occlusion pass (1 or 2), or the indirect light's gather (DAO_PASS_GATHER in shared.h, the walk of
// pass 1 that also sums each emitter's shadow times the light it reflects, into `indirect`): for
// every receiver, the shadow of the emitters of the disk hierarchy
// (emitterShadow in shared.h). A cluster with d^2 > tau * area stands in for its subtree, tau being
// the receiver's own (receiverThreshold: higher where the receiver is dark over the clip); leaves
// always count. Both switches (cluster or children, disk or faces) blend across a band of d^2
// (lodWeight in shared.h, push.lodBand), so the result is a continuous function of the pose. Pass 2 scales each emitter's shadow by that emitter's own pass-1 accessibility
// (accessibility.x, refitted) and blends with the receiver's pass 1. In the near field
// (d^2 < nearField * area) a leaf casts through the exact faces its vertex owns (polygonShadow;
// Refinement::ownedPolygons gives every near polygon to one of its corners), not through its disk.
//
// Two forms of the same walk (OcclusionSettings::walk; resolvedWalk in passes.h picks one), with
// identical results: each receiver evaluates exactly the nodes of its own stackless walk, in the
// same order, as the CPU reference does. Invocation i is the receiver of leaf i (or of the i-th
// listed leaf), so a subgroup holds neighbouring receivers (the leaves of a cluster are contiguous).
// - The receiver walk: every invocation walks on its own, loading each node through the texel
//   views (one vector gather per texel on llvmpipe). The subgroup runs until its longest walk ends.
// - The subgroup walk: the subgroup walks the hierarchy once, in lockstep. It loads a run of
//   sibling nodes with one load per lane and passes each node to every lane with
//   subgroupShuffle. It descends into a cluster when any of its receivers needs the children; a
//   receiver that accepts that cluster evaluates it and waits, idle, until the walk reaches the
//   cluster's next node. Every lane steps through the union of the subgroup's walks.
// On llvmpipe the receiver walk takes a third less time since the texel views (measured:
// docs/PERFORMANCE.md, session 14): a subgroup's longest walk is about a third shorter than the
// union of its walks. Both count their loop iterations against push.iterationLimit, the subgroup
// walk the union's steps, so under a low limit they are cut short at different points.
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_vote : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_KHR_shader_subgroup_shuffle : require
#extension GL_KHR_shader_subgroup_shuffle_relative : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = DAO_OCCLUSION_DISKS) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = DAO_OCCLUSION_NODES) readonly buffer Nodes { DiskNode nodes[]; };
layout(std430, binding = DAO_OCCLUSION_PASS1) buffer Pass1 { Occlusion pass1[]; };
layout(std430, binding = DAO_OCCLUSION_FINAL) buffer Final { Occlusion final[]; };
layout(std430, binding = DAO_OCCLUSION_EVALUATIONS) writeonly buffer Evaluations { uint evaluations[]; };
layout(std430, binding = DAO_OCCLUSION_BRUTE_STATES) buffer BruteStates { BruteState states[]; };
layout(std430, binding = DAO_OCCLUSION_RECEIVER_LEAVES) readonly buffer ReceiverLeaves { uint receiverLeaves[]; };
layout(std430, binding = DAO_OCCLUSION_REFINE_LIST) readonly buffer RefineList { uint refineCount; uint refineWords[]; };
layout(std430, binding = DAO_OCCLUSION_RADIANCE) readonly buffer Radiance { vec4 radiance[]; };
layout(std430, binding = DAO_OCCLUSION_INDIRECT) buffer Indirect { vec4 indirect[]; };
layout(std430, binding = DAO_OCCLUSION_FRAME_NEIGHBORS) readonly buffer FrameNeighbors { uint frameNeighbors[]; };
layout(std430, binding = DAO_OCCLUSION_DARKNESS) readonly buffer Darkness { float darkness[]; };
layout(binding = DAO_OCCLUSION_NODE_TEXELS) uniform samplerBuffer nodeTexels;
layout(binding = DAO_OCCLUSION_NODE_LINK_TEXELS) uniform usamplerBuffer nodeLinkTexels;
layout(binding = DAO_OCCLUSION_DISK_TEXELS) uniform samplerBuffer diskTexels;
layout(binding = DAO_OCCLUSION_OWNED_RANGES) uniform usamplerBuffer ownedRanges;      // AdjacencyRange, RG32UI
layout(binding = DAO_OCCLUSION_OWNED_POLYGONS) uniform usamplerBuffer ownedPolygons;  // RGBA32UI

// The index a step that changes nothing passes for its node (no node has it, nor DAO_NO_NODE).
#define DAO_STALLED_STEP 0xFFFFFFFEu

// Loads at per-lane indices go through the texel views (shared.h): vec4 k of node i, its links,
// disk i's position and area, near polygon k, and vertex v's range of owned polygons.
vec4 nodeVec(uint i, uint k) { return texelFetch(nodeTexels, int(4u * i + k)); }
uvec4 nodeLinks(uint i) { return texelFetch(nodeLinkTexels, int(4u * i + 2u)); }
vec3 diskPosition(uint i) { return texelFetch(diskTexels, int(2u * i)).xyz; }
uvec4 nearPolygon(uint k) { return texelFetch(ownedPolygons, int(k)); }
uvec2 ownedRange(uint v) { return texelFetch(ownedRanges, int(v)).xy; }

layout(push_constant) uniform Push { OcclusionPush push; };

// Which pipeline this is (OcclusionPass creates one per mode): the walk or the brute-force
// baseline, for pass 1 or 2, or the walk of the indirect light's gather, and the walk's form.
// Specialization constants
// rather than push constants: llvmpipe runs the code of untaken branches too, loads included,
// so only code the compiler folds away costs nothing (the gather's radiance loads, pass 2's
// accessibility loads and the brute force's state in the walk).
layout(constant_id = 0) const bool bruteForcePipeline = false;
layout(constant_id = 1) const bool gatherPipeline = false;
layout(constant_id = 2) const bool secondPass = false;
layout(constant_id = 3) const bool receiverWalkPipeline = false;
layout(constant_id = 4) const bool coverageCells = false;  // the cells instead of the bins (usesCoverageCells)
layout(constant_id = 5) const bool clusterMoments = false;  // the clusters' leaf-normal moments (ClusterNormals::Limit, Shadow)

// The bits of a node's leaf-normal moments (accessibility.yzw, NormalMoments in shared.h), read
// only by the pipeline that uses them (clusterMoments), and what the walk does with them.
uint clusterNormals() { return clusterMoments ? push.clusterNormals : DAO_CLUSTER_NORMALS_MEAN; }
uvec4 nodeMoments(uint i) { return clusterMoments ? texelFetch(nodeLinkTexels, int(4u * i + 3u)) : uvec4(0u); }

const uint pass = gatherPipeline ? DAO_PASS_GATHER : secondPass ? 2u : 1u;

float shadow = 0.0;
vec3 bent;
float threshold;  // this receiver's tau (receiverThreshold)
uint count = 0u;
// Loop iterations so far, against push.iterationLimit: every loop below stops there, and the walk
// is complete only when it reached its own end first. (A test of the loop variable after a loop
// that only ends one way could be folded to true by a compiler; this one cannot.)
uint iterations = 0u;
// Directional mode: far-field (disk) and near-field (face) shadow per direction bin, bin b in
// component b % 4 of vector b / 4. Named vectors instead of an array indexed by the bin: on
// llvmpipe a dynamically indexed local array is a per-lane scatter through memory.
vec3 frameT, frameB;
vec4 far0 = vec4(0.0), far1 = vec4(0.0), far2 = vec4(0.0), far3 = vec4(0.0);
vec4 near0 = vec4(0.0), near1 = vec4(0.0), near2 = vec4(0.0), near3 = vec4(0.0);
// Coverage cells (coverageCells): far and near shadow per cell, cell (i, j) in component i % 4 of
// vector 2 j + i / 4 (shared.h). Arrays indexed by constants only, the rows written out: no
// dynamic index (a scatter through memory on llvmpipe) and no loop (llvmpipe counts every loop
// iteration of an invocation against its limit).
#define DAO_EACH_CELL_VECTOR(X) X(0) X(1) X(2) X(3) X(4) X(5) X(6) X(7) X(8) X(9) X(10) X(11) X(12) X(13) X(14) X(15)
const vec4 zeroCells[DAO_CELL_VECTORS] = vec4[](vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0),
    vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0), vec4(0.0));
vec4 farCells[DAO_CELL_VECTORS] = zeroCells;
vec4 nearCells[DAO_CELL_VECTORS] = zeroCells;

#define DAO_CELL_ROW(cells, j, share) cells[2 * j] += (share) * x0; cells[2 * j + 1] += (share) * x1;
#define DAO_CELL_ROWS_OF(cells) \
    DAO_CELL_ROW(cells, 0, y0.x) DAO_CELL_ROW(cells, 1, y0.y) DAO_CELL_ROW(cells, 2, y0.z) DAO_CELL_ROW(cells, 3, y0.w) \
    DAO_CELL_ROW(cells, 4, y1.x) DAO_CELL_ROW(cells, 5, y1.y) DAO_CELL_ROW(cells, 6, y1.z) DAO_CELL_ROW(cells, 7, y1.w)

// A shadow s from direction v into the cells: its footprint's row shares times its column shares.
void addCellShadow(vec3 v, float s, bool near) {
    float w = cellFootprint(s, push.cellFootprint);
    vec4 x0, x1, y0, y1;
    cellShares(dot(v, frameT), w, x0, x1);
    cellShares(dot(v, frameB), w, y0, y1);
    y0 *= s;
    y1 *= s;
    if (near) {
        DAO_CELL_ROWS_OF(nearCells)
    } else {
        DAO_CELL_ROWS_OF(farCells)
    }
}
// The gather pass (DAO_PASS_GATHER): the light of the emitter being evaluated, the shadow-weighted
// sum of the emitters' light, and the plain sum of their shadows.
#define gather gatherPipeline
vec3 emitterLight = vec3(0.0);
NormalMoments emitterNormals;  // the emitter's leaf-normal moments (nodeMoments; unused without clusterMoments)
vec3 gathered = vec3(0.0);
float rawShadow = 0.0;

void addShadow(vec3 n, vec3 v, float s, bool near) {
    bent -= s * v;
    if (gather) {
        gathered += s * emitterLight;
        rawShadow += s;
    }
    if (push.directional == 0u) {
        shadow += s;
        return;
    }
    if (coverageCells) {
        addCellShadow(v, s, near);
        return;
    }
    vec4 s0, s1, s2, s3;
    binShares(frameT, frameB, n, v, s, s0, s1, s2, s3);
    if (near) {
        near0 += s0;
        near1 += s1;
        near2 += s2;
        near3 += s3;
    } else {
        far0 += s0;
        far1 += s1;
        far2 += s2;
        far3 += s3;
    }
}

// Shadow of leaf e, scaled by `scale`, through the exact polygons its vertex owns (the near field).
void faceShadow(vec3 p, vec3 n, uint receiver, DiskNode e, float scale) {
    float weight = scale * passWeight(pass, e);
    uint facing = emitterFacing(push.facing, e.links);
    uvec2 r = ownedRange(nodeVertex(e.links));
    for (uint k = r.x; k < r.x + r.y; ++k) {
        uvec4 g = nearPolygon(k);
        uvec4 f = castPolygon(g, receiver);
        if (f.x == DAO_NO_VERTEX) continue;
        uint corners = f.w == DAO_NO_VERTEX ? 3u : 4u;
        vec3 q[4];
        q[0] = diskPosition(f.x);
        q[1] = diskPosition(f.y);
        q[2] = diskPosition(f.z);
        q[3] = corners == 4u ? diskPosition(f.w) : q[2];
        uint polygonFacing = facing;
        if (corners == 4u && isJoinedQuad(g)) corners = joinedQuadCorners(p, q[0], q[1], q[2], q[3], polygonFacing);
        if (corners == 0u) continue;
        vec4 s = polygonShadow(p, n, q, corners, polygonFacing);
        if (s.w > 0.0) addShadow(n, s.xyz, weight * s.w, true);
    }
}

// The near-field list (DAO_NEAR_BLOCKS in shared.h): the stored blocks, and the open block.
uint nearBlocks[DAO_NEAR_BLOCKS];
uint nearMasks[DAO_NEAR_BLOCKS];
float nearScales[DAO_NEAR_BLOCKS];  // the subtree weight of the block's leaves
uint nearCount = 0u;
uint openBlock = 0u, openMask = 0u;
float openScale = 1.0;

// The near polygons that may cast (polygonMayCast), gathered by nearFaces before any is
// evaluated: the polygon's index in ownedPolygons with its leaf's facing in bits 30-31, and its
// weight (and its leaf, for the gather's light).
#define DAO_CAST_LIST 32u
uint castPolygons[DAO_CAST_LIST];
float castWeights[DAO_CAST_LIST];
uint castLeaves[DAO_CAST_LIST];
uint castCount = 0u;

// Near polygon k cast by a leaf facing `facing`: its corners in q and how many of them cast (0:
// none, the receiver being a corner of it; joinedQuadCorners may take one triangle of a joined
// quad and settle `facing`).
uint nearPolygonCorners(uint k, uint receiver, vec3 p, out vec3 q[4], inout uint facing) {
    uvec4 g = nearPolygon(k);
    uvec4 f = castPolygon(g, receiver);
    uint corners = f.x == DAO_NO_VERTEX ? 0u : f.w == DAO_NO_VERTEX ? 3u : 4u;
    uvec4 c = f.x == DAO_NO_VERTEX ? uvec4(receiver) : f;  // (a valid index to load)
    q[0] = diskPosition(c.x);
    q[1] = diskPosition(c.y);
    q[2] = diskPosition(c.z);
    q[3] = corners == 4u ? diskPosition(c.w) : q[2];
    if (corners == 4u && isJoinedQuad(g)) corners = joinedQuadCorners(p, q[0], q[1], q[2], q[3], facing);
    return corners;
}

// The faces of the listed near-field leaves, in two loops. The first runs over (leaf, face) pairs
// in one flat loop (on llvmpipe every loop runs its body at least once, masked, so a loop over
// faces nested in a loop over leaves would pay for an empty face loop per leaf) and keeps the
// polygons that may cast (polygonMayCast: about one in five); the second evaluates those
// (polygonShadow). The others cast exactly nothing, so the result is the one loop's, at a fraction
// of the cost: the subgroup's longest list of near polygons is about 60 on CesiumMan, of which
// about 20 may cast. When the cast list fills, it is evaluated and the first loop goes on.
// Returns false when the device ended a loop early (llvmpipe's loop limit counts every loop of the
// invocation together). Each leaf's faces count with its block's subtree weight times (1 - the
// weight of its disk).
bool nearFaces(vec3 p, vec3 n, uint receiver) {
    uint i = 0u;            // next block
    uint base = 0u, bits = 0u;  // leaves of the current block still to do
    float blockScale = 1.0;
    uint k = 0u, end = 0u;  // near polygons k .. end - 1 of the current leaf
    float weight = 1.0;
    uint facing = 0u, leaf = 0u;
    bool listed = false;  // every pair tested
    while (iterations < push.iterationLimit) {
        while (castCount < DAO_CAST_LIST && iterations < push.iterationLimit) {
            iterations++;
            if (k == end) {  // the next leaf
                if (bits == 0u) {
                    if (i == nearCount) {
                        listed = true;
                        break;
                    }
                    base = nearBlocks[i] << 5u;
                    bits = nearMasks[i];
                    blockScale = nearScales[i];
                    i++;
                }
                leaf = base + uint(findLSB(bits));
                bits &= bits - 1u;
                uvec4 leafLinks = uvec4(DAO_NO_NODE, DAO_NO_NODE, 0u, nodeLinks(leaf).w);  // (the vertex word)
                vec4 leafPositionArea = nodeVec(leaf, 0u);
                vec3 d = leafPositionArea.xyz - p;
                float faceShare = 1.0 - diskShare(dot(d, d), leafPositionArea.w, push.nearField, push.lodBand);
                weight = blockScale * faceShare * (secondPass ? nodeVec(leaf, 3u).x : 1.0);
                facing = emitterFacing(push.facing, leafLinks);
                uvec2 r = ownedRange(nodeVertex(leafLinks));
                k = r.x;
                end = r.x + r.y;
                if (k == end) continue;
            }
            vec3 q[4];
            uint polygonFacing = facing;
            uint corners = nearPolygonCorners(k, receiver, p, q, polygonFacing);
            if (corners != 0u && polygonMayCast(p, n, q, corners, polygonFacing)) {
                castPolygons[castCount] = k | (facing << 30u);  // (k < DAO_NEAR_POLYGON_LIMIT: OcclusionPass)
                castWeights[castCount] = weight;
                if (gather) castLeaves[castCount] = leaf;
                castCount++;
            }
            ++k;
        }
        uint c = 0u;
        for (; c < castCount && iterations < push.iterationLimit; ++c) {
            iterations++;
            uint polygonFacing = castPolygons[c] >> 30u;
            vec3 q[4];
            uint corners = nearPolygonCorners(castPolygons[c] & (DAO_NEAR_POLYGON_LIMIT - 1u), receiver, p, q, polygonFacing);
            if (gather) emitterLight = radiance[castLeaves[c]].rgb;
            vec4 s = polygonShadow(p, n, q, corners, polygonFacing);
            if (s.w > 0.0) addShadow(n, s.xyz, castWeights[c] * s.w, true);
        }
        bool evaluated = c == castCount;
        castCount = 0u;
        if (listed && evaluated) return true;
        if (!evaluated) break;
    }
    return false;
}

// Shadow of emitter node e through its disk, scaled by `scale` (0: a deposit of exact zeros, from
// direction 0 so that nothing undefined is multiplied by it).
void diskShadow(vec3 p, vec3 n, DiskNode e, float scale) {
    vec4 s = nodeShadow(p, n, e, push.kernel, push.facing, clusterNormals(), emitterNormals);
    float amount = s.w > 0.0 ? scale * passWeight(pass, e) * s.w : 0.0;
    addShadow(n, amount > 0.0 ? s.xyz : vec3(0.0), amount, false);
}

// Partial cluster blends of the walk, innermost first: the node where each blended subtree ends
// (DAO_NO_NODE: slot free) and the subtree weight to restore there. `scale` is the weight of the
// subtree the walk is in. Module-scope variables rather than an array or inout parameters, which
// llvmpipe keeps in memory.
float scale = 1.0;
uint blendEnd0 = DAO_NO_NODE, blendEnd1 = DAO_NO_NODE, blendEnd2 = DAO_NO_NODE, blendEnd3 = DAO_NO_NODE;
float blendScale0 = 1.0, blendScale1 = 1.0, blendScale2 = 1.0, blendScale3 = 1.0;

// A blended subtree that ends where the innermost one ends shares its slot: both end together and
// restore the same weight, so at most one subtree ends at any node.
void enterBlend(uint end, float w) {
    if (end != blendEnd0) {
        blendEnd3 = blendEnd2; blendScale3 = blendScale2;
        blendEnd2 = blendEnd1; blendScale2 = blendScale1;
        blendEnd1 = blendEnd0; blendScale1 = blendScale0;
        blendEnd0 = end; blendScale0 = scale;
    }
    scale *= 1.0 - w;
}

// Leaves the innermost blended subtree when the walk reaches its end node.
void leaveBlend(uint node) {
    if (blendEnd0 != node) return;
    scale = blendScale0;
    blendEnd0 = blendEnd1; blendScale0 = blendScale1;
    blendEnd1 = blendEnd2; blendScale1 = blendScale2;
    blendEnd2 = blendEnd3; blendScale2 = blendScale3;
    blendEnd3 = DAO_NO_NODE;
}

// The brute-force baseline: every leaf in [emitterBegin, emitterEnd), each lane on its own.
// Returns false when the device ended the loop early.
bool bruteForce(vec3 p, vec3 n, uint receiver) {
    uint i = push.emitterBegin;
    for (; i < push.emitterEnd && iterations < push.iterationLimit; ++i) {
        iterations++;
        DiskNode e = nodes[i];
        vec3 d = e.positionArea.xyz - p;
        count++;
        float share = diskShare(dot(d, d), e.positionArea.w, push.nearField, push.lodBand);
        if (share < 1.0) faceShadow(p, n, receiver, e, 1.0 - share);
        if (share > 0.0) diskShadow(p, n, e, share);
    }
    return i == push.emitterEnd;
}

// A block closed in this iteration of the receiver walk and not stored yet: list entry
// nearCount - 1 (storeClosedBlock stores it).
bool closedPending = false;
uint closedBlock = 0u, closedMask = 0u;
float closedScale = 1.0;

// Stores the pending closed block, if any.
void storeClosedBlock() {
    if (closedPending) {
        nearBlocks[nearCount - 1u] = closedBlock;
        nearMasks[nearCount - 1u] = closedMask;
        nearScales[nearCount - 1u] = closedScale;
    }
    closedPending = false;
}

// Stores the open block (if any) and leaves none open.
void closeNearBlock() {
    storeClosedBlock();
    if (openMask == 0u) return;
    nearBlocks[nearCount] = openBlock;
    nearMasks[nearCount] = openMask;
    nearScales[nearCount] = openScale;
    nearCount++;
    openMask = 0u;
}

// One step of either walk at node `index` (e): returns the node's weight against its children (1
// for a node below the horizon, which is passed over whole, unevaluated). When `evaluating`, the
// receiver evaluates it: through its disk, or for a near-field leaf listed for its faces (in the
// near-field list, DAO_NEAR_BLOCKS in shared.h), through the disk's share of it only.
//
// Written for llvmpipe, which runs every step's whole code, masked, whether a lane evaluates or
// not: selects rather than branches (the masks of branches cost more than the few selects:
// docs/PERFORMANCE.md, session 20), and a node that is not evaluated deposits a shadow of exactly
// 0. Without a branch, the deposits of the receiver walk's steps follow one another in one block,
// and llvmpipe writes the cells once per loop iteration instead of once per step.
//
// A block of the near-field list that closes is stored at the lane's own index, one word at a time
// per lane: the costliest part of a step. With `deferClosing` (the receiver walk) it is held
// (closedPending) until the loop iteration ends (storeClosedBlock), so that the four steps of an
// iteration share one store. A step that would close a second block in the same iteration does
// nothing and sets `stalled`: it runs again in the next iteration, so every receiver still takes
// the same steps in the same order, only not always four to an iteration.
bool stalled = false;
float walkStep(vec3 p, vec3 n, DiskNode e, uint index, bool evaluating, bool deferClosing) {
    bool leaving = blendEnd0 == index;  // (leaveBlend)
    float stepScale = leaving ? blendScale0 : scale;
    vec3 d = e.positionArea.xyz - p;
    float d2 = dot(d, d);
    bool below = nodeBelowHorizon(n, d, e, push.horizonCull);
    float limit = clusterLimit(e, n, d, d2, threshold, push.horizonScale, push.edgeScale, clusterNormals(), emitterNormals);
    float w = below ? 1.0 : nodeWeight(e, d2, limit, push.lodBand, !leaving && blendEnd3 != DAO_NO_NODE);
    bool evaluates = evaluating && w > 0.0 && !below;
    float disk = diskShare(d2, e.positionArea.w, push.nearField, push.lodBand);
    // Listing the leaf for its faces at the step's subtree weight; false when not wanted or the
    // list is full.
    bool wanted = evaluates && nodeIsLeaf(e.links) && disk < 1.0;
    uint block = index >> 5u;
    uint bit = 1u << (index & 31u);
    bool open = openMask != 0u;
    bool sameBlock = open && block == openBlock && stepScale == openScale;
    bool listed = wanted && (sameBlock || !open || nearCount + 1u < DAO_NEAR_BLOCKS);
    bool closing = listed && open && !sameBlock;
    stalled = deferClosing && closing && closedPending;
    bool taken = !stalled;
    leaveBlend(taken ? index : DAO_STALLED_STEP);
    count += evaluates && taken ? 1u : 0u;
    if (closing && !deferClosing) {
        nearBlocks[nearCount] = openBlock;
        nearMasks[nearCount] = openMask;
        nearScales[nearCount] = openScale;
    }
    bool held = deferClosing && closing && taken;
    closedPending = closedPending || held;
    closedBlock = held ? openBlock : closedBlock;
    closedMask = held ? openMask : closedMask;
    closedScale = held ? openScale : closedScale;
    nearCount += closing && taken ? 1u : 0u;
    bool opening = listed && !sameBlock && taken;
    openBlock = opening ? block : openBlock;
    openScale = opening ? stepScale : openScale;
    openMask = !(listed && taken) ? openMask : sameBlock ? openMask | bit : bit;
    float share = listed ? disk : w;  // of the disk
    diskShadow(p, n, e, evaluates && taken ? stepScale * share : 0.0);
    return w;
}

// One step of the receiver walk at node walkNode, which it moves on; a step past the walk's end
// (or past the iteration limit) loads node 0 and changes nothing, as a stalled one does.
uint walkNode;
void receiverStep(vec3 p, vec3 n) {
    bool stepping = walkNode != DAO_NO_NODE && iterations < push.iterationLimit;
    uint node = stepping ? walkNode : 0u;
    DiskNode e;
    e.positionArea = nodeVec(node, 0u);
    e.normalRadius = nodeVec(node, 1u);
    e.links = nodeLinks(node);
    e.accessibility = vec4(secondPass ? nodeVec(node, 3u).x : 1.0, 0.0, 0.0, 0.0);  // (pass 1 has none to pass on)
    if (gather) emitterLight = radiance[node].rgb;
    emitterNormals = unpackNormalMoments(nodeMoments(node), e.normalRadius.xyz);
    float w = walkStep(p, n, e, stepping ? node : DAO_STALLED_STEP, stepping, true);
    bool moved = stepping && !stalled;
    iterations += moved ? 1u : 0u;
    bool blend = moved && w < 1.0 && w > 0.0;
    if (blend) enterBlend(nodeNext(e.links), w);
    walkNode = !moved ? walkNode : w < 1.0 ? nodeFirstChild(e.links) : nodeNext(e.links);
}

// The receiver walk (see the top of the file), four steps per loop iteration. llvmpipe writes each
// variable that a loop carries once per iteration, through the mask of the lanes still in the
// loop (a blend and a store for each of the cells' 64 far floats), so steps that share an
// iteration share those writes: 7 % fewer instructions per frame than one step an iteration
// (docs/PERFORMANCE.md, session 27). The block of the near-field list that closes in an iteration
// is stored once at its end (walkStep's deferClosing): 5 % fewer again. A subgroup's last
// iteration wastes at most three steps. Returns false when the device ended the walk early.
bool receiverWalk(vec3 p, vec3 n, uint receiver, bool hasReceiver) {
    walkNode = hasReceiver ? push.root : DAO_NO_NODE;
    while (walkNode != DAO_NO_NODE && iterations < push.iterationLimit) {
        receiverStep(p, n);
        receiverStep(p, n);
        receiverStep(p, n);
        receiverStep(p, n);
        storeClosedBlock();
    }
    uint node = walkNode;
    closeNearBlock();
    bool facesDone = nearFaces(p, n, receiver);
    return node == DAO_NO_NODE && facesDone;
}

// The subgroup walk (see the top of the file). `hasReceiver` is false for lanes past the last
// receiver; they take part in the subgroup operations and evaluate nothing. Returns false when the
// device ended the walk early.
bool subgroupWalk(vec3 p, vec3 n, uint receiver, bool hasReceiver) {
    uint nodeCount = uint(nodes.length());
    uint lane = gl_SubgroupInvocationID;
    bool waiting = !hasReceiver;  // idle until the walk reaches node `resume`
    uint resume = DAO_NO_NODE;  // never reached: a lane past the end stays idle
    uint node = push.root;        // the same in every lane
    while (node != DAO_NO_NODE && iterations < push.iterationLimit) {
        // A run of siblings starting at `node`, one per lane: lane l holds node + l while each
        // node's next is the node after it (a last child's next lies on a higher level).
        uint mine = min(node + lane, nodeCount - 1u);
        vec4 runPositionArea = nodeVec(mine, 0u);
        vec4 runNormalRadius = nodeVec(mine, 1u);
        uvec4 runLinks = nodeLinks(mine);
        runLinks.z = 0u;  // (the child count is not used)
        float runAccessibility = secondPass ? nodeVec(mine, 3u).x : 1.0;  // (pass 1 has none to pass on)
        vec4 runRadiance = gather ? radiance[mine] : vec4(0.0);
        uvec4 runMoments = nodeMoments(mine);
        uint previousNext = subgroupShuffleUp(runLinks.y, 1u);
        bool inRun = lane == 0u || (node + lane < nodeCount && previousNext == node + lane);
        uvec4 breaks = subgroupBallot(!inRun);
        uint run = breaks == uvec4(0u) ? gl_SubgroupSize : subgroupBallotFindLSB(breaks);
        // A partly filled subgroup: only the lanes that exist hold nodes.
        run = min(run, subgroupBallotBitCount(subgroupBallot(true)));
        uint following = DAO_NO_NODE;
        for (uint c = 0u; c < run; ++c) {
            iterations++;
            DiskNode e;
            e.positionArea = subgroupShuffle(runPositionArea, c);
            e.normalRadius = subgroupShuffle(runNormalRadius, c);
            e.links = subgroupShuffle(runLinks, c);
            e.accessibility = vec4(secondPass ? subgroupShuffle(runAccessibility, c) : 1.0, 0.0, 0.0, 0.0);
            emitterLight = gather ? subgroupShuffle(runRadiance, c).rgb : vec3(0.0);
            emitterNormals = unpackNormalMoments(clusterMoments ? subgroupShuffle(runMoments, c) : uvec4(0u), e.normalRadius.xyz);
            uint index = node + c;
            if (waiting && index == resume) waiting = false;
            float w = walkStep(p, n, e, index, !waiting, false);
            bool open = !waiting && w < 1.0;
            if (subgroupAny(open)) {
                // Some receiver needs the children: those that accepted this cluster whole skip its
                // subtree; those in its blend band also walk it, at the remaining weight.
                if (!waiting && !open) {
                    waiting = true;
                    resume = nodeNext(e.links);
                } else if (open && w > 0.0) {
                    enterBlend(nodeNext(e.links), w);
                }
                following = nodeFirstChild(e.links);
                break;
            }
            following = nodeNext(e.links);
        }
        node = following;
    }
    closeNearBlock();
    bool facesDone = nearFaces(p, n, receiver);
    return node == DAO_NO_NODE && facesDone;
}

// This invocation's slot in the refine list (spreadBlock in shared.h: the list's blocks spread
// evenly over the dispatch, in order), or DAO_NO_VERTEX.
uint refinedIndex() {
    uint group = gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
    uint blocks = (refineCount + DAO_GROUP_SIZE - 1u) / DAO_GROUP_SIZE;
    uint block = spreadBlock(group, gl_NumWorkGroups.x * gl_NumWorkGroups.y, blocks);
    return block == DAO_NO_VERTEX ? DAO_NO_VERTEX : block * DAO_GROUP_SIZE + gl_LocalInvocationID.x;
}

void main() {
    bool refined = push.listed == DAO_RECEIVERS_REFINED;
    uint index = refined ? refinedIndex() : DAO_INVOCATION_INDEX;
    bool hasReceiver = index < (refined ? refineCount : push.receiverCount);
    if (subgroupAll(!hasReceiver)) return;  // (a refine list is dispatched at its largest size)
    // Receiver = the vertex of leaf `leaf` (leaves are the first nodes); coarse receivers are a
    // list of leaves, ascending (or sorted within each workgroup's block by OrderPass for the
    // receiver walk), so a workgroup still holds neighbours.
    uint leaf = !hasReceiver || refined ? 0u : push.listed == DAO_RECEIVERS_LISTED ? receiverLeaves[index] : index;
    uint v = !hasReceiver ? 0u : refined ? refineWords[2u * index] : nodeVertex(nodes[leaf].links);
    vec3 p = disks[v].positionArea.xyz;
    vec3 n = disks[v].normal.xyz;
    bent = n;
    threshold = receiverThreshold(push.threshold, push.darkThreshold, darkness[v], push.darkFrom, push.darkTo);
    frameT = frameTangent(n, diskPosition(frameNeighbors[v]) - p);
    frameB = cross(n, frameT);
    // llvmpipe ends any invocation's loops after 65535 iterations in total
    // (LP_MAX_TGSI_LOOP_ITERATIONS); a walk cut short is flagged so the host can refuse the result.
    bool complete = true;
    if (bruteForcePipeline) {
        if (!hasReceiver) return;
        if ((push.chunkFlags & DAO_CHUNK_FIRST) == 0u) {
            // (field by field: the bins' pipelines read only the first four vectors of each array)
            vec4 bentShadow = states[v].bentShadow;
            uvec4 countFlags = states[v].countFlags;
            bent = bentShadow.xyz;
            shadow = bentShadow.w;
            count = countFlags.x;
            complete = countFlags.y == 0u;
            if (coverageCells) {
#define DAO_LOAD_CELLS(k) nearCells[k] = states[v].nearCells[k]; farCells[k] = states[v].farCells[k];
                DAO_EACH_CELL_VECTOR(DAO_LOAD_CELLS)
            } else {
                near0 = states[v].nearCells[0]; near1 = states[v].nearCells[1];
                near2 = states[v].nearCells[2]; near3 = states[v].nearCells[3];
                far0 = states[v].farCells[0]; far1 = states[v].farCells[1];
                far2 = states[v].farCells[2]; far3 = states[v].farCells[3];
            }
        }
        complete = bruteForce(p, n, v) && complete;
        if ((push.chunkFlags & DAO_CHUNK_LAST) == 0u) {
            if (coverageCells) {
#define DAO_STORE_CELLS(k) states[v].nearCells[k] = nearCells[k]; states[v].farCells[k] = farCells[k];
                DAO_EACH_CELL_VECTOR(DAO_STORE_CELLS)
            } else {
                states[v].nearCells[0] = near0; states[v].nearCells[1] = near1; states[v].nearCells[2] = near2;
                states[v].nearCells[3] = near3;
                states[v].farCells[0] = far0; states[v].farCells[1] = far1; states[v].farCells[2] = far2;
                states[v].farCells[3] = far3;
            }
            states[v].bentShadow = vec4(bent, shadow);
            states[v].countFlags = uvec4(count, complete ? 0u : 1u, 0u, 0u);
            return;
        }
    } else {
        complete = receiverWalkPipeline ? receiverWalk(p, n, v, hasReceiver) : subgroupWalk(p, n, v, hasReceiver);
        if (!hasReceiver) return;
    }
    if (push.directional != 0u && coverageCells) {
#define DAO_RESOLVE_CELLS(k) addResolvedCells(shadow, nearCells[k], farCells[k], cellMeasures(k));
        DAO_EACH_CELL_VECTOR(DAO_RESOLVE_CELLS)
    } else if (push.directional != 0u) {
        addResolvedBins(shadow, near0, far0);
        addResolvedBins(shadow, near1, far1);
        addResolvedBins(shadow, near2, far2);
        addResolvedBins(shadow, near3, far3);
    }
    if (gather) {
        // The bins' resolved shadow (or the plain sum, clamped) over the plain sum of the shadows.
        float resolved = clamp(shadow, 0.0, 1.0);
        vec4 own = vec4(rawShadow > 0.0 ? gathered * (resolved / rawShadow) : vec3(0.0), 0.0);
        // A refined vertex mixes its own light into the carried one (refineWeight), as it does
        // its accessibility.
        if (refined) own = indirect[v] + uintBitsToFloat(refineWords[2u * index + 1u]) * (own - indirect[v]);
        indirect[v] = own;
        // The occlusion pass's counts stay; a gather cut short is flagged the same way.
        if (!complete) evaluations[v] = count | DAO_WALK_CUT_SHORT;
        return;
    }
    float len = length(bent);
    Occlusion o;
    o.bentAccessibility = vec4(len > 0.0 ? bent / len : n, 1.0 - clamp(shadow, 0.0, 1.0));
    // A refined vertex mixes its own result into the carried one (refineWeight).
    float refineMix = refined ? uintBitsToFloat(refineWords[2u * index + 1u]) : 1.0;
    if (pass == 1u) {
        if (refined) o.bentAccessibility = mixRefined(pass1[v].bentAccessibility, o.bentAccessibility, refineMix);
        pass1[v] = o;
        if (push.passes == 1u) final[v] = o;
    } else {
        o.bentAccessibility.w = push.blend * o.bentAccessibility.w + (1.0 - push.blend) * pass1[v].bentAccessibility.w;
        if (refined) o.bentAccessibility = mixRefined(final[v].bentAccessibility, o.bentAccessibility, refineMix);
        final[v] = o;
    }
    evaluations[v] = count | (complete ? 0u : DAO_WALK_CUT_SHORT);
}
