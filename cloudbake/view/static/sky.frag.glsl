// The skybox (README, "Skybox faces"): six faces side by side (px nx py ny pz nz), each the picture
// a 90° camera takes along its axis, not mirrored. The face and texel are chosen here from
// the view ray with those image-right and image-up axes, so no cube-map flip applies.
precision highp float;
precision highp int;

uniform highp sampler2D faces;   // (6·size) × size, sRGB-encoded RGBA8, row 0 at the top
uniform float faceSize;
uniform mat4 inverseViewProjection;  // clip → world direction (camera rotation only)

in vec2 ndc;
out vec4 fragColor;

vec3 srgbDecode(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

// (face index, (image-right, image-up) in [-1, 1]) for direction d.
vec3 faceCoordinates(vec3 d) {
  vec3 a = abs(d);
  if (a.x >= a.y && a.x >= a.z) {
    return d.x > 0.0 ? vec3(0.0, d.z / a.x, d.y / a.x) : vec3(1.0, -d.z / a.x, d.y / a.x);
  }
  if (a.y >= a.z) {
    return d.y > 0.0 ? vec3(2.0, d.x / a.y, d.z / a.y) : vec3(3.0, d.x / a.y, -d.z / a.y);
  }
  return d.z > 0.0 ? vec3(4.0, -d.x / a.z, d.y / a.z) : vec3(5.0, d.x / a.z, d.y / a.z);
}

void main() {
  vec4 far = inverseViewProjection * vec4(ndc, 1.0, 1.0);
  vec3 face = faceCoordinates(normalize(far.xyz / far.w));
  // Texel coordinates inside the face, kept half a texel from its edges (no bleed).
  vec2 texel = clamp(vec2(0.5 + 0.5 * face.y, 0.5 - 0.5 * face.z) * faceSize,
                     vec2(0.5), vec2(faceSize - 0.5));
  vec2 uv = vec2((face.x * faceSize + texel.x) / (6.0 * faceSize), texel.y / faceSize);
  fragColor = vec4(srgbDecode(texture(faces, uv).rgb), 1.0);
}
