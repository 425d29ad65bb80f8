// The G-buffer's encoding, shared by the pass that writes it and the passes that read
// it (deferred lighting; later the ray-traced tiers). Per view, at the view's largest
// size: depth (D32), hdr (RGBA16F: emissive, then light is added), albedo (RGBA8 sRGB),
// normals (RGBA16F: the shading normal and the interpolated surface normal, each
// octahedral), material (RGBA8: metallic, roughness, occlusion).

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
