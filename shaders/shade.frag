#version 450
// Shade pass, fragment stage. shaded: the base colour (factor x COLOR_0 x texture) lit by a
// sky/ground environment looked up with the bent normal and scaled by accessibility, plus a key
// light on the surface normal, plus the indirect light when it is on; albedo: the base colour unlit; ao: accessibility as grey; bent: the
// bent normal as colour; clusters: a colour per hierarchy cluster; normals: surface normals.
#extension GL_GOOGLE_include_directive : require
#include "shared.h"

layout(push_constant) uniform Push { ShadePush push; };

layout(location = 0) in vec4 inSurface;  // see shade.vert
layout(location = 1) in vec4 inColor;
#ifdef DAO_SHADE_WITH_INDIRECT
layout(location = 2) in vec3 inIndirect;  // the variant for indirect light only (shade.vert)
#endif
// The base colour texture of the draw (sRGB, decoded by the sampler); white for none.
layout(set = DAO_SHADE_TEXTURE_SET, binding = 0) uniform sampler2D baseColorTexture;

layout(location = 0) out vec4 outColor;

// The colour attachment is sRGB: values meant to be read back as bytes (accessibility, vectors)
// are decoded here so the PNG holds them linearly (byte = value * 255).
vec3 storeAsBytes(vec3 v) {
    v = clamp(v, 0.0, 1.0);
    return mix(v / 12.92, pow((v + 0.055) / 1.055, vec3(2.4)), greaterThan(v, vec3(0.04045)));
}

void main() {
    vec3 albedo = inColor.rgb * texture(baseColorTexture, vec2(inSurface.w, inColor.w)).rgb;
    if (push.mode == DAO_MODE_ALBEDO) {
        outColor = vec4(albedo, 1.0);
    } else if (push.mode != DAO_MODE_SHADED) {
        outColor = vec4(storeAsBytes(inSurface.rgb), 1.0);
    } else {
        // Two-sided: light the side that faces the camera (open sheets, capes).
        float side = gl_FrontFacing ? 1.0 : -1.0;
        float accessibility = inSurface.x;
        float bentY = side * inSurface.y;
        float lightCosine = side * inSurface.z;
        // The environment and the key light (directIrradiance in shared.h), and the indirect light.
        // (The indirect light was gathered for the front side; the back of an open sheet gets none.)
#ifdef DAO_SHADE_WITH_INDIRECT
        vec3 c = albedo * (directIrradiance(accessibility, bentY, lightCosine) + (side > 0.0 ? inIndirect : vec3(0.0)));
#else
        vec3 c = albedo * directIrradiance(accessibility, bentY, lightCosine);
#endif
        c = c / (1.0 + 0.25 * c);  // gentle roll-off instead of a hard clip
        outColor = vec4(c, 1.0);
    }
}
