#version 430
// The eye pass's splat s(f) = 2f³ − 3f² + 1 (Harris & Lastra 2001), into both six-way targets.
noperspective in vec2 corner;
flat in vec4 positive;
flat in vec4 negative;
layout(location = 0) out vec4 out_positive;
layout(location = 1) out vec4 out_negative;

void main() {
    float f = min(length(corner), 1.0);
    float s = (2.0 * f - 3.0) * f * f + 1.0;
    out_positive = positive * s;
    out_negative = negative * s;
}
