#version 430
// Camera-facing billboards of the eye pass (spec/shading.md, "Eye pass"). One instance per
// particle, already in back-to-front order; per-instance attributes (llvmpipe fetches vertex
// attributes several times faster than it loads SSBOs).
in vec4 in_particle;  // centre − C, R_k
in vec4 in_colour;    // C_k, v0·w_k

uniform mat4 u_view_projection;
uniform vec3 u_right;
uniform vec3 u_up;

out vec2 v_local;        // position on the billboard in units of R_k: f = |v_local|
flat out vec4 v_colour;  // C_k, opacity

void main() {
    v_local = vec2(gl_VertexID & 1, gl_VertexID >> 1) * 2.0 - 1.0;
    vec3 corner = in_particle.xyz + (u_right * v_local.x + u_up * v_local.y) * in_particle.w;
    gl_Position = u_view_projection * vec4(corner, 1.0);
    v_colour = in_colour;
}
