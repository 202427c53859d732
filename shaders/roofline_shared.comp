#version 450
// dao-bench --roofline: emitters shared across the subgroup with subgroupShuffle (roofline.glsl).
#extension GL_GOOGLE_include_directive : require
#define DAO_ROOFLINE_SHARED
#include "roofline.glsl"
