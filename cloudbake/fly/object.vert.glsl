#version 430
// An opaque object's triangles, positions relative to the eye, one flat normal per vertex.
uniform mat4 view_projection;
in vec3 position;
in vec3 normal;
out vec3 v_normal;

void main() {
    v_normal = normal;
    gl_Position = view_projection * vec4(position, 1.0);
}
