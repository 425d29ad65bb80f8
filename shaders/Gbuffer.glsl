// The G-buffer's encoding, shared by the pass that writes it and the passes that read
// it (deferred lighting; later the ray-traced tiers). Per view, at the view's largest
// size: depth (D32), hdr (RGBA16F: emissive, then light is added), albedo (RGBA8 sRGB),
// normals (RGBA16F: the shading normal and the interpolated surface normal, each
// octahedral), material (RGBA8: metallic, roughness, occlusion), and on frames drawn with
// motion vectors (RenderToggles::motion_vectors) motion (RGBA16F, motionVector below).

// Motion of the surface point seen at this pixel: xy = where it was in the previous frame
// of this view id minus where it is now, in pixels of this frame's view (x right, y down;
// pixel + xy = its previous position, scale by previous size / current size to index a
// history image of another size); z = 1 where that previous position is known, 0 where it
// is not (new view id, new or keyless instance, history gap: xy is 0 then); w = the
// point's view depth (metres) in the previous camera, for disocclusion tests against last
// frame's depth (0 without history). Pixels nothing was drawn on (sky) keep the clear
// value, all 0. No jitter: the projection is the same every frame.
vec4 motionVector(vec4 clip, vec4 prev_clip, bool known, vec2 size) {
    if (!known || prev_clip.w <= 0.0) return vec4(0.0);
    const vec2 now = (clip.xy / clip.w * 0.5 + 0.5) * size;
    const vec2 before = (prev_clip.xy / prev_clip.w * 0.5 + 0.5) * size;
    return vec4(before - now, 1.0, prev_clip.w);
}

vec2 octEncode(vec3 n) {
    n /= abs(n.x) + abs(n.y) + abs(n.z);
    vec2 p = n.xy;
    if (n.z < 0.0) p = (1.0 - abs(n.yx)) * vec2(n.x >= 0.0 ? 1.0 : -1.0, n.y >= 0.0 ? 1.0 : -1.0);
    return p;
}

vec3 octDecode(vec2 p) {
    vec3 n = vec3(p, 1.0 - abs(p.x) - abs(p.y));
    float t = max(-n.z, 0.0);
    n.x += n.x >= 0.0 ? -t : t;
    n.y += n.y >= 0.0 ? -t : t;
    return normalize(n);
}
