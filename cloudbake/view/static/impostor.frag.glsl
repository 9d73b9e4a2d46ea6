// The three frames blended with their weights, premultiplied linear RGBA out (drawn with
// ONE, ONE_MINUS_SRC_ALPHA). atlas.png is 8-bit sRGB, straight or premultiplied alpha as the
// manifest's images say: decoded here per texel, so blending stays linear (atlas.exr is
// already linear and premultiplied: both flags off). With a depth map (`parallax`), each
// frame is first reprojected into the view through it (parallax.glsl and frames.frag.glsl,
// prepended); with a spread map too (`volumetric`), marched as a volume.
uniform highp sampler2D atlas;
uniform bool srgbEncoded;
uniform bool straightAlpha;

vec3 srgbDecode(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(vec3(0.04045), c));
}

vec4 decoded(vec4 c) {
  if (srgbEncoded) c.rgb = srgbDecode(c.rgb);
  if (straightAlpha) c.rgb *= c.a;
  return c;
}

vec4 frameTexel(vec4 rect) {
  // vUv.y = 1 at the quad's top; rect y counts from the atlas' top row.
  return decoded(texture(atlas, rect.xy + vec2(vUv.x, 1.0 - vUv.y) * rect.zw));
}

// The decoded atlas bilinear between texels a and b (fractions t).
vec4 atlasBetween(ivec2 a, ivec2 b, vec2 t) {
  vec4 top = mix(decoded(texelFetch(atlas, a, 0)), decoded(texelFetch(atlas, ivec2(b.x, a.y), 0)), t.x);
  vec4 bottom = mix(decoded(texelFetch(atlas, ivec2(a.x, b.y), 0)), decoded(texelFetch(atlas, b, 0)), t.x);
  return mix(top, bottom, t.y);
}

vec4 parallaxTexel(ivec2 node) {
  ivec2 a, b;
  vec2 t;
  parallaxTexels(node, a, b, t);
  return atlasBetween(a, b, t);
}

// parallax.glsl's marchColour: the decoded atlas, bilinear on the rect's texel centres.
vec4 marchColour(int k, vec4 rect, vec2 f) {
  ivec2 a, b;
  vec2 t;
  bilinearTexels(rect, f, a, b, t);
  return atlasBetween(a, b, t);
}

void main() {
  if (parallax && volumetric) {
    fragColor = volumeBlend();
    return;
  }
  if (parallax) {
    fragColor = vWeights.x * parallaxTexel(vNode0) + vWeights.y * parallaxTexel(vNode1)
              + vWeights.z * parallaxTexel(vNode2);
    return;
  }
  fragColor = vWeights.x * frameTexel(vRect0) + vWeights.y * frameTexel(vRect1)
            + vWeights.z * frameTexel(vRect2);
}
