#version 430
// s(f) = v0·w·(2f³ − 3f² + 1), f = r/R (Harris & Lastra 2001, the particle splat), premultiplied.
#ifdef POINTS
uniform vec2 viewport_origin;   // the frame's viewport corner in the framebuffer (whole pixels)
flat in vec3 centre_radius_px;
#elif defined(EYE_PHASE)
in vec2 corner;                 // perspective-correct: a billboard at an angle to the image plane
#else
noperspective in vec2 corner;
#endif
flat in vec4 colour_opacity;
#ifdef DEPTH
flat in float depth;            // the splat centre's depth along the view axis, in radii
layout(location = 0) out vec4 frag;
layout(location = 1) out vec4 frag_depth;  // (depth·s, depth²·s, 0, s): the weighted depth and its square
#elif defined(SIXWAY)
flat in vec4 negative;
layout(location = 0) out vec4 frag;
layout(location = 1) out vec4 frag_negative;  // the six-way negative map (shading/sixway)
#else
out vec4 frag;
#endif

void main() {
#ifdef POINTS
    // From this pixel's centre, not gl_PointCoord: llvmpipe snaps a sprite's square to its
    // sub-pixel grid, which would move the kernel by up to 1/512 px.
    vec2 corner = (gl_FragCoord.xy - viewport_origin - centre_radius_px.xy) / centre_radius_px.z;
#endif
    // min() instead of discard: the kernel is 0 at f = 1, and adding 0 leaves the texel as it was.
    float f = min(length(corner), 1.0);
    frag = colour_opacity * ((2.0 * f - 3.0) * f * f + 1.0);
#ifdef DEPTH
    // The same ONE, ONE_MINUS_SRC_ALPHA blend as the colour: Σ depth_k·s_k·T_front(k) (spec/impostors.md),
    // and in green Σ depth_k²·s_k·T_front(k), which an RG attachment keeps (--maps spread).
    frag_depth = vec4(depth * frag.a, depth * depth * frag.a, 0.0, frag.a);
#endif
#ifdef SIXWAY
    frag_negative = negative * ((2.0 * f - 3.0) * f * f + 1.0);
#endif
}
