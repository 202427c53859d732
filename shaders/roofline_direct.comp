#version 450
// dao-bench --roofline: each emitter read from the storage buffer in the loop (roofline.glsl).
#extension GL_GOOGLE_include_directive : require
#include "roofline.glsl"
