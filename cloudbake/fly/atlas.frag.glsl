#version 430
// A baked impostor: the weighted sum of the three frames the runtime blends (Amplify
// Impostors' triangle of the grid cell; atlas/runtime.py), premultiplied linear RGBA.
uniform sampler2D atlas;
uniform vec4 rects[3];   // x, y (from the top), w, h of each frame's content, in texels
uniform float weights[3];
uniform vec2 atlas_size;
in vec2 v_uv;
out vec4 colour;

void main() {
    vec4 sum = vec4(0.0);
    for (int k = 0; k < 3; ++k) {
        vec2 texel = rects[k].xy + vec2(v_uv.x, 1.0 - v_uv.y) * rects[k].zw;
        sum += weights[k] * texture(atlas, texel / atlas_size);
    }
    colour = sum;
}
