// One triangle over the whole screen; ndc for the passes that need the view ray.
precision highp float;
in vec3 position;
out vec2 ndc;
void main() {
  ndc = position.xy;
  gl_Position = vec4(position.xy, 0.0, 1.0);
}
