#version 430
// A full-screen strip; each corner carries the view ray through it (not normalised).
uniform vec3 right;
uniform vec3 up;
uniform vec3 forward;
uniform vec2 tan_half;  // tan(fov_x / 2), tan(fov_y / 2)
out vec3 v_ray;

void main() {
    vec2 corner = vec2(gl_VertexID & 1, gl_VertexID >> 1) * 2.0 - 1.0;
    v_ray = forward + corner.x * tan_half.x * right + corner.y * tan_half.y * up;
    gl_Position = vec4(corner, 0.0, 1.0);
}
