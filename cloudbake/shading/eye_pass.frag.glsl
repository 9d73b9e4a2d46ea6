#version 430
// s(f) = v0·w·(2f³ − 3f² + 1), f = r/R (Harris & Lastra 2001, the particle splat), premultiplied.
noperspective in vec2 corner;
flat in vec4 colour_opacity;
out vec4 frag;

void main() {
    // min() instead of discard: the kernel is 0 at f = 1, and adding 0 leaves the texel as it was.
    float f = min(length(corner), 1.0);
    frag = colour_opacity * ((2.0 * f - 3.0) * f * f + 1.0);
}
