#version 450
// Shade pass, fragment stage: sky/ground hemisphere light plus a key light on the surface normal.
// (Occlusion-aware shading with accessibility and bent normals replaces the hemisphere term once
// the occlusion passes exist.)
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(push_constant) uniform Push { ShadePush push; };

layout(location = 0) in vec3 inWorldPosition;
layout(location = 1) in vec3 inNormal;
layout(location = 2) in vec4 inColor;

layout(location = 0) out vec4 outColor;

void main() {
    vec3 n = normalize(inNormal);
    // Two-sided: light the side that faces the camera.
    vec3 toCamera = normalize(push.cameraPosition.xyz - inWorldPosition);
    if (dot(n, toCamera) < 0.0) n = -n;
    if (push.mode == DAO_MODE_NORMALS) {
        outColor = vec4(0.5 * n + 0.5, 1.0);
        return;
    }
    vec3 sky = vec3(0.60, 0.68, 0.80);
    vec3 ground = vec3(0.30, 0.27, 0.24);
    vec3 ambient = mix(ground, sky, 0.5 * n.y + 0.5);
    float key = max(dot(n, push.lightDirection.xyz), 0.0);
    vec3 c = inColor.rgb * (0.55 * ambient + 0.75 * key * vec3(1.0, 0.96, 0.90));
    outColor = vec4(c, 1.0);
}
