#version 430
// Eye pass (Harris & Lastra 2001, the eye pass): camera-facing billboards, colour with the phase per light
// (per draw through an orthographic camera; per particle with EYE_PHASE, a perspective one).
// POINTS (the eye pass): one point sprite per particle, covering its billboard's square; llvmpipe
// shades vertices on the calling thread, so one vertex per particle instead of four is most of a
// large cloud's frame. The fragment works the billboard coordinate out from its own pixel centre.
// Otherwise 4 vertices per particle from an index buffer (sprites too large for GL's point-size
// limit), or the bare floor's instanced quad (INSTANCED).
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
#ifdef EYE_PHASE
// Perspective (shading/eye_phase.py): each particle's own θ, cos θ_l = l_dir · normalize(eye − c_k);
// EYE_PHASE 0 Rayleigh, 1 isotropic, 2 Henyey–Greenstein; EYE_PHASE_ROWS = n_lights (≤ 8).
uniform vec3 eye;               // the camera's eye, in the cloud's frame (as centre_radius)
uniform vec3 row_dir[8];        // each lit row's unit light direction
uniform vec4 row_term[8];       // (1 − g², 1 + g², 2g, s): p_row = s·p + (1 − s), HG with g

float row_phase(int row, vec3 towards_eye) {
    vec4 t = row_term[row];
#if EYE_PHASE == 2
    float d = t.y - t.z * dot(row_dir[row], towards_eye);
    return t.x / (d * sqrt(d));  // (1 − g²) / (1 + g² − 2g·cos θ)^(3/2)
#elif EYE_PHASE == 0
    float c = dot(row_dir[row], towards_eye);
    return t.w * (0.75 * (1.0 + c * c)) + (1.0 - t.w);
#else
    return 1.0;
#endif
}
#endif

#ifdef POINTS
uniform vec2 viewport_size;     // pixels of this frame's viewport
uniform float pixels_per_unit;  // viewport pixels per world unit (orthographic: constant)
uniform float point_margin;     // pixels added to the sprite: its edge only ever gets kernel 0
flat out vec3 centre_radius_px; // the billboard's centre (from the viewport's corner) and radius
#else
#ifdef EYE_PHASE
out vec2 corner;                // perspective: interpolated across the billboard in depth
#else
noperspective out vec2 corner;  // orthographic: w = 1, nothing to correct
#endif
#endif
flat out vec4 colour_opacity;   // premultiplied: (C_k·a, a)
#ifdef DEPTH
uniform vec3 towards_viewer;    // the camera's axis, cloud → viewer (orthographic frames only)
uniform float inv_radius;       // 1 / the bounding radius: depth in radii
flat out float depth;           // signed from the plane through the centre, + towards the viewer
#endif
#ifdef SIXWAY
// Six-way maps (shading/sixway): Ambient holds two vec4s per particle, its six unit lights this
// frame, premultiplied: [2k] = (+x, +y, +z, a) out as colour_opacity, [2k + 1] = (-x, -y, -z, a).
flat out vec4 negative;
#endif

void main() {
#ifdef POINTS
    uint k = order[gl_VertexID];
#else
    const vec2 corners[4] = vec2[4](vec2(-1, -1), vec2(1, -1), vec2(-1, 1), vec2(1, 1));
#ifdef INSTANCED
    uint k = order[gl_InstanceID];
    corner = corners[gl_VertexID];
#else
    uint k = order[gl_VertexID >> 2];
    corner = corners[gl_VertexID & 3];
#endif
#endif
    vec4 cr = centre_radius[k];
#ifdef DEPTH
    depth = dot(cr.xyz, towards_viewer) * inv_radius;
#endif
#ifdef SIXWAY
    colour_opacity = ambient_opacity[2u * k];
    negative = ambient_opacity[2u * k + 1u];
#else
    vec4 colour = ambient_opacity[k];
#ifdef EYE_PHASE
    // A centre at the eye has no direction to it: θ = 90° there, not normalize(0)'s NaN (its
    // billboard's plane holds the eye, seen edge-on, but rounding may leave a sliver).
    vec3 to_eye = eye - cr.xyz;
    vec3 towards_eye = dot(to_eye, to_eye) > 0.0 ? normalize(to_eye) : vec3(0.0);
    for (int l = 0; l < EYE_PHASE_ROWS; ++l) {  // a constant: unrolled, the uniforms direct
        colour += lit[l * n_particles + int(k)] * row_phase(l, towards_eye);
    }
#else
    for (int l = 0; l < n_lights; ++l) {
        colour += lit[l * n_particles + int(k)] * phases[l];
    }
#endif
    colour_opacity = colour;
#endif
#ifdef POINTS
    gl_Position = view_projection * vec4(cr.xyz, 1.0);
    float radius_px = cr.w * pixels_per_unit;
    centre_radius_px = vec3((gl_Position.xy * 0.5 + 0.5) * viewport_size, radius_px);
    gl_PointSize = 2.0 * radius_px + point_margin;
#else
    vec3 p = cr.xyz + (corner.x * right + corner.y * up) * cr.w;
    gl_Position = view_projection * vec4(p, 1.0);
#endif
}
