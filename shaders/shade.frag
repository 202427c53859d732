#version 450
// Shade pass, fragment stage. shaded: a sky/ground environment looked up with the bent normal and
// scaled by accessibility, plus a key light on the surface normal; ao: accessibility as grey; bent:
// the bent normal as colour; clusters: a colour per hierarchy cluster; normals: surface normals.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(push_constant) uniform Push { ShadePush push; };

layout(location = 0) in vec3 inWorldPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;
layout(location = 3) in vec4 inBentAccessibility;
layout(location = 4) flat in uint inCluster;

layout(location = 0) out vec4 outColor;

// The colour attachment is sRGB: values meant to be read back as bytes (accessibility, vectors)
// are decoded here so the PNG holds them linearly (byte = value * 255).
vec3 storeAsBytes(vec3 v) {
    v = clamp(v, 0.0, 1.0);
    return mix(v / 12.92, pow((v + 0.055) / 1.055, vec3(2.4)), greaterThan(v, vec3(0.04045)));
}

vec3 clusterColor(uint id) {
    uint h = id * 2654435761u;
    h ^= h >> 15;
    h *= 2246822519u;
    h ^= h >> 13;
    return vec3(float(h & 255u), float((h >> 8) & 255u), float((h >> 16) & 255u)) / 255.0 * 0.8 + 0.2;
}

// Irradiance of a sky/ground hemisphere environment for direction d (linear in d.y).
vec3 environment(vec3 d) {
    vec3 sky = vec3(0.62, 0.70, 0.85);
    vec3 ground = vec3(0.32, 0.29, 0.26);
    return mix(ground, sky, 0.5 * d.y + 0.5);
}

void main() {
    vec3 n = normalize(inNormal);
    vec3 bent = length(inBentAccessibility.xyz) > 0.0 ? normalize(inBentAccessibility.xyz) : n;
    float accessibility = clamp(inBentAccessibility.w, 0.0, 1.0);
    // Two-sided: light the side that faces the camera (open sheets, capes).
    vec3 toCamera = normalize(push.cameraPosition.xyz - inWorldPosition);
    bool back = dot(n, toCamera) < 0.0;
    if (push.mode == DAO_MODE_AO) {
        outColor = vec4(storeAsBytes(vec3(accessibility)), 1.0);
    } else if (push.mode == DAO_MODE_BENT) {
        outColor = vec4(storeAsBytes(0.5 * bent + 0.5), 1.0);
    } else if (push.mode == DAO_MODE_CLUSTERS) {
        outColor = vec4(storeAsBytes(clusterColor(inCluster)), 1.0);
    } else if (push.mode == DAO_MODE_NORMALS) {
        outColor = vec4(storeAsBytes(0.5 * n + 0.5), 1.0);
    } else {
        if (back) {
            n = -n;
            bent = -bent;
        }
        // The key light has no shadow map; accessibility darkens it partly so contact still reads.
        float key = max(dot(n, push.lightDirection.xyz), 0.0) * (0.35 + 0.65 * accessibility);
        vec3 c = inColor.rgb * (1.0 * accessibility * environment(bent) + 0.35 * key * vec3(1.0, 0.96, 0.90));
        c = c / (1.0 + 0.25 * c);  // gentle roll-off instead of a hard clip
        outColor = vec4(c, 1.0);
    }
}
