#version 450
// Occlusion pass (1 or 2): for every receiver, a stackless walk of the disk hierarchy sums the
// shadow of the emitters (emitterShadow in shared.h). A cluster with d^2 > tau * area stands in
// for its subtree; leaves always count. Pass 2 scales each emitter's shadow by that emitter's own
// pass-1 accessibility (normalAccessibility.w, refitted) and blends with the receiver's pass 1.
// In the near field (d^2 < nearField * area) a leaf casts through the exact faces around its vertex
// (polygonShadow, each face weighted 1/n like the disk's area), not through its disk.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(local_size_x = DAO_GROUP_SIZE) in;

layout(std430, binding = 0) readonly buffer Disks { Disk disks[]; };
layout(std430, binding = 1) readonly buffer Nodes { DiskNode nodes[]; };
layout(std430, binding = 2) buffer Pass1 { Occlusion pass1[]; };
layout(std430, binding = 3) writeonly buffer Final { Occlusion final[]; };
layout(std430, binding = 4) writeonly buffer Evaluations { uint evaluations[]; };
layout(std430, binding = 5) readonly buffer Faces { uvec4 faces[]; };
layout(std430, binding = 6) readonly buffer Ranges { AdjacencyRange ranges[]; };
layout(std430, binding = 7) readonly buffer AdjacentFaces { uint adjacentFaces[]; };
layout(std430, binding = 8) buffer BruteStates { BruteState states[]; };

layout(push_constant) uniform Push { OcclusionPush push; };

float shadow = 0.0;
vec3 bent;
uint count = 0u;
// Directional mode: far-field (disk) and near-field (face) shadow per direction bin.
vec3 frameT, frameB;
float farBins[DAO_BINS];
float nearBins[DAO_BINS];

void addShadow(vec3 n, vec3 v, float s, bool near) {
    bent -= s * v;
    if (push.directional == 0u) {
        shadow += s;
    } else if (near) {
        nearBins[directionBin(frameT, frameB, n, v)] += s;
    } else {
        farBins[directionBin(frameT, frameB, n, v)] += s;
    }
}

void accumulate(vec3 p, vec3 n, uint receiver, DiskNode e, float d2) {
    float weight = push.pass == 2u ? e.normalAccessibility.w : 1.0;
    uint facing = emitterFacing(push.facing, e.links.w);
    count++;
    if (e.links.x == DAO_NO_VERTEX && d2 < push.nearField * e.positionArea.w) {
        AdjacencyRange r = ranges[e.links.w & DAO_VERTEX_MASK];
        for (uint k = r.begin; k < r.begin + r.count; ++k) {
            uvec4 f = faces[adjacentFaces[k]];
            if (f.x == receiver || f.y == receiver || f.z == receiver || f.w == receiver) continue;
            uint corners = f.w == DAO_NO_VERTEX ? 3u : 4u;
            vec3 q[4];
            q[0] = disks[f.x].positionArea.xyz;
            q[1] = disks[f.y].positionArea.xyz;
            q[2] = disks[f.z].positionArea.xyz;
            q[3] = corners == 4u ? disks[f.w].positionArea.xyz : q[2];
            vec4 s = polygonShadow(p, n, q, corners, facing);
            if (s.w > 0.0) addShadow(n, s.xyz, weight * s.w / float(corners), true);
        }
        return;
    }
    vec4 s = emitterShadow(p, n, e.positionArea.xyz, e.normalAccessibility.xyz, e.positionArea.w, push.kernel, facing);
    if (s.w > 0.0) addShadow(n, s.xyz, weight * s.w, false);
}

void main() {
    uint v = DAO_INVOCATION_INDEX;
    if (v >= push.receiverCount) return;
    // llvmpipe ends any invocation's loops after 65535 iterations in total
    // (LP_MAX_TGSI_LOOP_ITERATIONS); a walk cut short is flagged so the host can refuse the result.
    bool complete = true;
    vec3 p = disks[v].positionArea.xyz;
    vec3 n = disks[v].normal.xyz;
    bent = n;
    frameT = tangentOf(n);
    frameB = bitangentOf(n);
    for (int i = 0; i < DAO_BINS; ++i) {
        farBins[i] = 0.0;
        nearBins[i] = 0.0;
    }
    if (push.brute != 0u) {
        if ((push.chunkFlags & DAO_CHUNK_FIRST) == 0u) {
            BruteState st = states[v];
            bent = st.bentShadow.xyz;
            shadow = st.bentShadow.w;
            count = st.countFlags.x;
            complete = st.countFlags.y == 0u;
            for (int i = 0; i < DAO_BINS; ++i) {
                farBins[i] = st.farBins[i / 4][i % 4];
                nearBins[i] = st.nearBins[i / 4][i % 4];
            }
        }
        uint done = push.emitterBegin;
        for (uint i = push.emitterBegin; i < push.emitterEnd; ++i) {
            vec3 d = nodes[i].positionArea.xyz - p;
            accumulate(p, n, v, nodes[i], dot(d, d));
            done = i + 1u;
        }
        complete = complete && done == push.emitterEnd;
        if ((push.chunkFlags & DAO_CHUNK_LAST) == 0u) {
            BruteState st;
            st.bentShadow = vec4(bent, shadow);
            st.countFlags = uvec4(count, complete ? 0u : 1u, 0u, 0u);
            for (int i = 0; i < DAO_BINS; ++i) {
                st.farBins[i / 4][i % 4] = farBins[i];
                st.nearBins[i / 4][i % 4] = nearBins[i];
            }
            states[v] = st;
            return;
        }
    } else {
        uint node = push.root;
        while (node != DAO_NO_VERTEX) {
            DiskNode e = nodes[node];
            vec3 d = e.positionArea.xyz - p;
            float d2 = dot(d, d);
            if (e.links.x == DAO_NO_VERTEX || d2 > push.threshold * e.positionArea.w) {
                accumulate(p, n, v, e, d2);
                node = e.links.y;
            } else {
                node = e.links.x;
            }
        }
        complete = node == DAO_NO_VERTEX;
    }
    if (push.directional != 0u) {
        // Near faces are the first layer in their bins and always count; far shadow fills the
        // rest of a bin up to its share of the hemisphere.
        for (int i = 0; i < DAO_BINS; ++i) {
            shadow += max(nearBins[i], min(nearBins[i] + farBins[i], 1.0 / float(DAO_BINS)));
        }
    }
    float len = length(bent);
    Occlusion o;
    o.bentAccessibility = vec4(len > 0.0 ? bent / len : n, 1.0 - clamp(shadow, 0.0, 1.0));
    if (push.pass == 1u) {
        pass1[v] = o;
        if (push.passes == 1u) final[v] = o;
    } else {
        o.bentAccessibility.w = push.blend * o.bentAccessibility.w + (1.0 - push.blend) * pass1[v].bentAccessibility.w;
        final[v] = o;
    }
    evaluations[v] = count | (complete ? 0u : DAO_WALK_CUT_SHORT);
}
