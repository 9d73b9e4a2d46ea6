#version 430
// Simple lit shading: ambient plus two-sided Lambert from the first light (linear RGB).
uniform vec3 albedo;
uniform vec3 towards_light;
uniform vec3 light_colour;
in vec3 v_normal;
out vec4 colour;

void main() {
    float lambert = abs(dot(normalize(v_normal), towards_light));
    colour = vec4(albedo * (0.25 + lambert * light_colour), 1.0);
}
