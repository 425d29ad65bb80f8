#version 460
// One triangle that covers the viewport at the far plane (depth 1, so the sky drawn
// after the scene shows only where nothing else did); uv 0..1 over the view.
layout(location = 0) out vec2 out_uv;

void main() {
    vec2 p = vec2((gl_VertexIndex << 1) & 2, gl_VertexIndex & 2);
    out_uv = p;
    gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
}
