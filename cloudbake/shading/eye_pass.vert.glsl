#version 430
// Eye pass (spec/shading.md): camera-facing billboards, colour with the phase function per light.
layout(std430, binding = 0) readonly buffer Particles { vec4 centre_radius[]; };   // xyz: from the centre
layout(std430, binding = 1) readonly buffer Ambient { vec4 ambient_opacity[]; };  // rgb: ambient·tint, a: v0·w
layout(std430, binding = 2) readonly buffer Lit { vec4 lit[]; };                  // [light * n + k]: L_k,l
layout(std430, binding = 3) readonly buffer Order { uint order[]; };              // back to front

uniform mat4 view_projection;
uniform vec3 right;
uniform vec3 up;
uniform vec3 towards_eye;       // w: unit, cloud -> viewer (orthographic: the same for all)
uniform int n_particles;
uniform int n_lights;
uniform vec3 light_dirs[8];     // the direction each light travels
uniform int phase_kind;         // 0 rayleigh, 1 isotropic, 2 henyey-greenstein (×4π)
uniform float hg_g;

out vec2 corner;
flat out vec4 colour_opacity;

float phase(float c) {
    if (phase_kind == 0) return 0.75 * (1.0 + c * c);
    if (phase_kind == 1) return 1.0;
    float d = 1.0 + hg_g * hg_g - 2.0 * hg_g * c;
    return (1.0 - hg_g * hg_g) / (d * sqrt(d));
}

void main() {
    const vec2 corners[4] = vec2[4](vec2(-1, -1), vec2(1, -1), vec2(-1, 1), vec2(1, 1));
    uint k = order[gl_InstanceID];
    vec4 cr = centre_radius[k];
    corner = corners[gl_VertexID];
    vec3 colour = ambient_opacity[k].rgb;
    for (int l = 0; l < n_lights; ++l) {
        colour += lit[l * n_particles + int(k)].rgb * phase(dot(light_dirs[l], towards_eye));
    }
    colour_opacity = vec4(colour, ambient_opacity[k].a);
    vec3 p = cr.xyz + (corner.x * right + corner.y * up) * cr.w;
    gl_Position = view_projection * vec4(p, 1.0);
}
