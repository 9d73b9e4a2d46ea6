#version 430
// s = v0·w_k·(2f³ − 3f² + 1), premultiplied (C·s, s) for ONE, ONE_MINUS_SRC_ALPHA.
in vec2 v_local;
flat in vec4 v_colour;

out vec4 frag;

void main() {
    float f = length(v_local);
    if (f >= 1.0) {
        discard;
    }
    float s = v_colour.a * ((2.0 * f - 3.0) * f * f + 1.0);
    frag = vec4(v_colour.rgb * s, s);
}
