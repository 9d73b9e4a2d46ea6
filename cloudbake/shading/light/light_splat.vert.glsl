#version 430
// One quad per particle around its splat disc, in light-buffer texel space (light/buffer.py).
layout(std430, binding = 0) readonly buffer Splats { vec4 splats[]; };  // x, y, rho, opacity
layout(std430, binding = 1) readonly buffer Colours { float colours[]; };

uniform float u_size;  // L
uniform int u_first;   // light-order index of instance 0

// Half a texel beyond the disc (QUAD_MARGIN_TEXELS) so every centre with r < rho is rasterised.
const float MARGIN = 0.5;

flat out vec4 v_splat;
flat out float v_colour;

void main() {
    int k = u_first + gl_InstanceID;
    vec4 sp = splats[k];
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1) * 2.0 - 1.0;
    vec2 texel = sp.xy + corner * (sp.z + MARGIN);
    gl_Position = vec4(texel / u_size * 2.0 - 1.0, 0.0, 1.0);
    v_splat = sp;
    v_colour = colours[k];
}
