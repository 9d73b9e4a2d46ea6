#version 430
out vec4 frag;

void main() {
    frag = vec4(0.25, 0.25, 0.25, 0.25);  // constant premultiplied colour
}
