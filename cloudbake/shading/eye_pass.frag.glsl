#version 430
// s(f) = v0·w·(2f³ − 3f² + 1), f = r/R (spec/shading.md, "The particle model"), premultiplied.
in vec2 corner;
flat in vec4 colour_opacity;
out vec4 frag;

void main() {
    float f = length(corner);
    if (f >= 1.0) discard;
    float s = colour_opacity.a * ((2.0 * f - 3.0) * f * f + 1.0);
    frag = vec4(colour_opacity.rgb * s, s);
}
