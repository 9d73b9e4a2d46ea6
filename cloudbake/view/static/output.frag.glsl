// The linear, premultiplied scene (a half-float target) to the sRGB canvas.
precision highp float;
uniform highp sampler2D scene;
in vec2 ndc;
out vec4 fragColor;

vec3 srgbEncode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
  fragColor = vec4(srgbEncode(texelFetch(scene, ivec2(gl_FragCoord.xy), 0).rgb), 1.0);
}
