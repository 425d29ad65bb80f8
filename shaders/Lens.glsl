// A view's lens: the one mapping between a view's pixels and the world, used by every pass
// that turns a pixel into a ray or a G-buffer depth into a position (the ray-traced G-buffer,
// deferred lighting, rt-shadows' mask, restir-di / restir-gi, the reference) and by motion
// vectors (a point projected through the previous frame's lens). uv is 0..1 over the view
// (x right, y down; a pixel's centre is (p + 0.5) / size).
//
// Pinhole (LANTERN_LENS_PINHOLE): the view's projection matrices; the depth target holds the
// raster's clip z / w. Fisheye (LANTERN_LENS_FISHEYE, equidistant): the ray at theta = r / f
// off the view axis, r the pixel's distance from the view's centre in view widths; the depth
// target holds the ray distance t as t / (t + 1) (a pinhole depth does not exist past 90°), and
// a fisheye's "view depth" (reservoirs, motion.w) is that distance, not a z. Needs Common.glsl.

// The view-space direction (x right, y up, -z forward) of a fisheye's uv.
vec3 fisheyeDirection(LensGpu lens, vec2 uv, float aspect) {
    vec2 q = (uv - 0.5) * vec2(1.0, aspect);  // view widths from the centre, y down
    float r = length(q);
    float theta = min(r / lens.f, kPi);
    vec2 along = r > 0.0 ? q / r : vec2(0.0);
    return vec3(along.x * sin(theta), -along.y * sin(theta), -cos(theta));
}

// The world direction of the ray through `uv` (normalised).
vec3 lensRay(ViewGpu v, vec2 uv) {
    if (v.lens.kind == LANTERN_LENS_FISHEYE)
        return normalize(fisheyeDirection(v.lens, uv, v.viewport.w / v.viewport.z) * mat3(v.view));
    vec4 far_point = v.inv_view_proj * vec4(uv * 2.0 - 1.0, 1.0, 1.0);
    return normalize(far_point.xyz / far_point.w - v.camera_position.xyz);
}

// Where `world` lands in a view with `lens`: `camera` is the view-projection matrix for a
// pinhole, the world-to-view matrix for a fisheye (lensCamera / lensPrevCamera pick it);
// `depth`: the pinhole's clip w (view depth), the fisheye's distance. False where the point is
// behind a pinhole or straight behind a fisheye (uv may then lie outside 0..1 too: callers
// test that themselves).
bool lensProject(LensGpu lens, mat4 camera, float aspect, vec3 world, out vec2 uv,
                 out float depth) {
    if (lens.kind == LANTERN_LENS_FISHEYE) {
        vec3 d = (camera * vec4(world, 1.0)).xyz;
        depth = length(d);
        if (depth <= 0.0) return false;
        d /= depth;
        float theta = acos(clamp(-d.z, -1.0, 1.0));
        float s = length(d.xy);
        if (s <= 1e-7 && d.z > 0.0) return false;
        vec2 along = s > 1e-7 ? vec2(d.x, -d.y) / s : vec2(0.0);
        uv = along * (lens.f * theta) / vec2(1.0, aspect) + 0.5;
        return true;
    }
    vec4 clip = camera * vec4(world, 1.0);
    depth = clip.w;
    if (clip.w <= 0.0) return false;
    uv = clip.xy / clip.w * 0.5 + 0.5;
    return true;
}

mat4 lensCamera(ViewGpu v) { return v.lens.kind == LANTERN_LENS_FISHEYE ? v.view : v.view_proj; }
mat4 lensPrevCamera(ViewGpu v) {
    return v.prev_lens.kind == LANTERN_LENS_FISHEYE ? v.prev_view : v.prev_view_proj;
}

// What the depth target holds for a surface point (the ray-traced G-buffer writes it).
float lensStoreDepth(ViewGpu v, vec3 world) {
    if (v.lens.kind == LANTERN_LENS_FISHEYE) {
        float t = length(world - v.camera_position.xyz);
        return t / (t + 1.0);
    }
    vec4 clip = v.view_proj * vec4(world, 1.0);
    return clip.z / clip.w;
}

// The surface point at `uv` from the depth target's value there (< 1: not the sky).
vec3 lensPosition(ViewGpu v, vec2 uv, float stored) {
    if (v.lens.kind == LANTERN_LENS_FISHEYE)
        return v.camera_position.xyz + lensRay(v, uv) * (stored / max(1.0 - stored, 1e-7));
    vec4 h = v.inv_view_proj * vec4(uv * 2.0 - 1.0, stored, 1.0);
    return h.xyz / h.w;
}

// The view depth the reuse passes compare (reservoirs, motion.w): a pinhole's view z in
// metres, a fisheye's distance.
float lensViewDepth(ViewGpu v, vec3 world) {
    if (v.lens.kind == LANTERN_LENS_FISHEYE) return length(world - v.camera_position.xyz);
    return -(v.view[0][2] * world.x + v.view[1][2] * world.y + v.view[2][2] * world.z +
             v.view[3][2]);
}
