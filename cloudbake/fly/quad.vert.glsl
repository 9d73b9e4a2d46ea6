#version 430
// An impostor's quad: corners relative to the eye (float32 keeps its precision near the
// camera), through the current camera; a screen impostor passes clip coordinates and identity.
uniform mat4 view_projection;
in vec3 position;
in vec2 uv;
out vec2 v_uv;

void main() {
    v_uv = uv;
    gl_Position = view_projection * vec4(position, 1.0);
}
