// The three frames blended with their weights, premultiplied linear RGBA out (drawn with
// ONE, ONE_MINUS_SRC_ALPHA). atlas.png is 8-bit sRGB, straight or premultiplied alpha as the
// manifest's images say: decoded here per texel, so blending stays linear (atlas.exr is
// already linear and premultiplied: both flags off).
precision highp float;
precision highp int;

uniform highp sampler2D atlas;
uniform bool srgbEncoded;
uniform bool straightAlpha;

in vec2 vUv;
flat in vec4 vRect0;
flat in vec4 vRect1;
flat in vec4 vRect2;
flat in vec3 vWeights;

out vec4 fragColor;

vec3 srgbDecode(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

vec4 frameTexel(vec4 rect) {
  // vUv.y = 1 at the quad's top; rect y counts from the atlas' top row.
  vec4 c = texture(atlas, rect.xy + vec2(vUv.x, 1.0 - vUv.y) * rect.zw);
  if (srgbEncoded) c.rgb = srgbDecode(c.rgb);
  if (straightAlpha) c.rgb *= c.a;
  return c;
}

void main() {
  fragColor = vWeights.x * frameTexel(vRect0) + vWeights.y * frameTexel(vRect1)
            + vWeights.z * frameTexel(vRect2);
}
