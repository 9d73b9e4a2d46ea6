#version 430
// s = opacity·(2f³ − 3f² + 1), f = r/ρ at the texel centre (Harris & Lastra 2001, the particle splat).
flat in vec4 v_splat;  // x, y, rho, opacity
flat in float v_colour;

out vec4 frag;
#ifdef OPACITY_EXPONENT
// Octave i of the multiple-scattering model splats opacity 1 − (1 − s)^e, e = bⁱ (--model octaves).
uniform float u_opacity_exponent;
#endif

void main() {
    float f = length(gl_FragCoord.xy - v_splat.xy) / v_splat.z;
    if (f >= 1.0) {
        discard;
    }
    float s = v_splat.w * ((2.0 * f - 3.0) * f * f + 1.0);
#ifdef OPACITY_EXPONENT
    s = 1.0 - pow(max(1.0 - s, 0.0), u_opacity_exponent);
#endif
    // Premultiplied, blended ONE, ONE_MINUS_SRC_ALPHA: dst = c·s + (1 − s)·dst.
    frag = vec4(v_colour * s, 0.0, 0.0, s);
}
