#version 430
// The fill-rate floor: the eye pass's billboards in stored order, no colours, no sorting.
in vec4 in_particle;  // centre − C, R_k

uniform mat4 u_view_projection;
uniform vec3 u_right;
uniform vec3 u_up;

void main() {
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1) * 2.0 - 1.0;
    vec3 position = in_particle.xyz + (u_right * corner.x + u_up * corner.y) * in_particle.w;
    gl_Position = u_view_projection * vec4(position, 1.0);
}
