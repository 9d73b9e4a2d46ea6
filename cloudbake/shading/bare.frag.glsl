#version 430
// The fill-rate floor of the bake benchmark: the same billboards, a constant colour, no kernel.
noperspective in vec2 corner;
flat in vec4 colour_opacity;
out vec4 frag;

void main() {
    frag = vec4(0.25, 0.25, 0.25, 0.25);
}
