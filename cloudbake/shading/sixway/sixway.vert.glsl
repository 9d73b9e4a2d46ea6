#version 430
// Six-way maps (README, "Relightable frames"): the eye pass's billboards, order and kernel, each
// particle lit by six unit lights along the frame's axes, no ambient, untinted. A light's I_k is
// a weighted sum of up to three rows of the transmittance buffer: the exact route's own row
// (weight 1) or the fast route's three nearest precomputed directions.
layout(std430, binding = 0) readonly buffer Particles { vec4 centre_radius[]; };   // xyz: from the centre
layout(std430, binding = 1) readonly buffer Scatter { vec4 scatter_opacity[]; };  // (a·τ·γ/(4π)·v0·w, v0·w, 0, 0)
layout(std430, binding = 2) readonly buffer Transmittance { float transmittance[]; };  // [row * n + k]
layout(std430, binding = 3) readonly buffer Order { uint order[]; };              // back to front

uniform mat4 view_projection;
uniform vec3 right;
uniform vec3 up;
uniform int n_particles;
uniform ivec3 rows[6];          // per light (+x, +y, +z, -x, -y, -z): its transmittance rows
uniform vec3 weights[6];        // and their weights (summing to 1)
uniform float phases[6];        // p(θ) of each light this frame (orthographic: one per frame)

noperspective out vec2 corner;
flat out vec4 positive;         // premultiplied: (+x, +y, +z, a)
flat out vec4 negative;         // premultiplied: (-x, -y, -z, a); a replaced by 0 on read-back

void main() {
    const vec2 corners[4] = vec2[4](vec2(-1, -1), vec2(1, -1), vec2(-1, 1), vec2(1, 1));
    uint k = order[gl_VertexID >> 2];
    corner = corners[gl_VertexID & 3];
    vec4 cr = centre_radius[k];
    vec2 sa = scatter_opacity[k].xy;
    float lit[6];
    for (int i = 0; i < 6; ++i) {
        ivec3 r = rows[i] * n_particles + int(k);
        vec3 t = vec3(transmittance[r.x], transmittance[r.y], transmittance[r.z]);
        lit[i] = sa.x * dot(weights[i], t) * phases[i];
    }
    positive = vec4(lit[0], lit[1], lit[2], sa.y);
    negative = vec4(lit[3], lit[4], lit[5], sa.y);
    vec3 p = cr.xyz + (corner.x * right + corner.y * up) * cr.w;
    gl_Position = view_projection * vec4(p, 1.0);
}
