#version 430
// Eye pass (Harris & Lastra 2001, the eye pass): camera-facing billboards, colour with the phase per light.
// The eye pass draws 4 vertices per particle from an index buffer (llvmpipe shades vertices 8 at a
// time; an instance of 4 wastes half of them); the bare floor keeps its instanced quad (INSTANCED).
layout(std430, binding = 0) readonly buffer Particles { vec4 centre_radius[]; };   // xyz: from the centre
layout(std430, binding = 1) readonly buffer Ambient { vec4 ambient_opacity[]; };  // (ambient·tint·a, a), a = v0·w
layout(std430, binding = 2) readonly buffer Lit { vec4 lit[]; };                  // [light * n + k]: L_k,l·a
layout(std430, binding = 3) readonly buffer Order { uint order[]; };              // back to front

uniform mat4 view_projection;
uniform vec3 right;
uniform vec3 up;
uniform int n_particles;
uniform int n_lights;
uniform float phases[8];        // p(θ_l) this frame: orthographic, so the same for every particle

noperspective out vec2 corner;  // orthographic: w = 1, nothing to correct
flat out vec4 colour_opacity;   // premultiplied: (C_k·a, a)

void main() {
    const vec2 corners[4] = vec2[4](vec2(-1, -1), vec2(1, -1), vec2(-1, 1), vec2(1, 1));
#ifdef INSTANCED
    uint k = order[gl_InstanceID];
    corner = corners[gl_VertexID];
#else
    uint k = order[gl_VertexID >> 2];
    corner = corners[gl_VertexID & 3];
#endif
    vec4 cr = centre_radius[k];
    vec4 colour = ambient_opacity[k];
    for (int l = 0; l < n_lights; ++l) {
        colour += lit[l * n_particles + int(k)] * phases[l];
    }
    colour_opacity = colour;
    vec3 p = cr.xyz + (corner.x * right + corner.y * up) * cr.w;
    gl_Position = view_projection * vec4(p, 1.0);
}
