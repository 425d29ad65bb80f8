#version 460
#extension GL_GOOGLE_include_directive : require
#define LANTERN_GBUFFER_MASKED
#define LANTERN_GBUFFER_MOTION
#include "GbufferMain.glsl"
