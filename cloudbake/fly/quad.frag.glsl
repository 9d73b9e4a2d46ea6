#version 430
// Premultiplied RGBA straight from the impostor texture (blend ONE, ONE_MINUS_SRC_ALPHA).
uniform sampler2D image;
in vec2 v_uv;
out vec4 colour;

void main() {
    colour = texture(image, v_uv);
}
