#version 430
// Six-way maps (README, "Relightable frames"): the eye pass's billboards, order and kernel, each
// particle lit by six unit lights along the frame's axes, no ambient, untinted. Its six values
// this frame come premultiplied from the host (routes.py), as the colour pass's L_k,l do.
layout(std430, binding = 0) readonly buffer Particles { vec4 centre_radius[]; };   // xyz: from the centre
layout(std430, binding = 1) readonly buffer Lit { vec4 lit[]; };   // [2k]: (+x, +y, +z, a), [2k + 1]: (-x, -y, -z, a)
layout(std430, binding = 2) readonly buffer Order { uint order[]; };              // back to front

uniform mat4 view_projection;
uniform vec3 right;
uniform vec3 up;

noperspective out vec2 corner;
flat out vec4 positive;         // premultiplied: (+x, +y, +z, a)
flat out vec4 negative;         // premultiplied: (-x, -y, -z, a); a replaced by 0 on read-back

void main() {
    const vec2 corners[4] = vec2[4](vec2(-1, -1), vec2(1, -1), vec2(-1, 1), vec2(1, 1));
    uint k = order[gl_VertexID >> 2];
    corner = corners[gl_VertexID & 3];
    vec4 cr = centre_radius[k];
    positive = lit[2 * k];
    negative = lit[2 * k + 1];
    vec3 p = cr.xyz + (corner.x * right + corner.y * up) * cr.w;
    gl_Position = view_projection * vec4(p, 1.0);
}
