// A six-way bake relit (README, "Relightable frames"): each of the three frames' two maps
// under the sun in that frame's own basis (vLight*, from impostor.vert.glsl): d = the unit
// direction towards the sun, w_i = positive_i where d_i ≥ 0 else negative_i, T = Σ d_i² w_i,
// colour = T × light colour + ambient × opacity (atlas/relight.py); then the frames blended
// with their weights exactly as impostor.frag.glsl blends colour, premultiplied linear RGBA
// out. The maps are linear; the EXRs premultiplied, the PNGs as the manifest says (straight:
// both maps' colour times positive's alpha, the negative map's own alpha being 0). With a
// depth map (`parallax`), each frame's maps are read where parallax.glsl puts
// them: relighting is linear in the maps, as atlas/relight.py relights then reprojects
// (parallax.glsl and frames.frag.glsl, prepended).
uniform highp sampler2D positive;
uniform highp sampler2D negative;
uniform bool straightAlpha;
uniform vec3 lightColour;   // the sun's colour × intensity × the maps' value_scale
uniform float ambient;      // the bake's model.ambient
uniform float exposure;     // the cloud's exposure factor (that of its 8-bit outputs)

flat in vec3 vLight0;
flat in vec3 vLight1;
flat in vec3 vLight2;

vec4 relit(vec4 p, vec3 n, vec3 d) {
  float t = dot(mix(n, p.rgb, step(0.0, d)), d * d);
  return vec4(exposure * (t * lightColour + ambient * p.a), p.a);
}

vec4 relitTexel(vec4 rect, vec3 d) {
  // vUv.y = 1 at the quad's top; rect y counts from the atlas' top row.
  vec2 uv = rect.xy + vec2(vUv.x, 1.0 - vUv.y) * rect.zw;
  vec4 p = texture(positive, uv);
  vec3 n = texture(negative, uv).rgb;
  if (straightAlpha) {
    p.rgb *= p.a;
    n *= p.a;
  }
  return relit(p, n, d);
}

// Positive's RGBA and negative's RGB of one texel, premultiplied: (p, n.r, n.g, n.b) as a pair.
void mapsAt(ivec2 texel, out vec4 p, out vec3 n) {
  p = texelFetch(positive, texel, 0);
  n = texelFetch(negative, texel, 0).rgb;
  if (straightAlpha) {
    p.rgb *= p.a;
    n *= p.a;
  }
}

// Both maps bilinear between texels a and b (fractions t), relit towards d.
vec4 relitBetween(ivec2 a, ivec2 b, vec2 t, vec3 d) {
  vec4 p00, p10, p01, p11;
  vec3 n00, n10, n01, n11;
  mapsAt(a, p00, n00);
  mapsAt(ivec2(b.x, a.y), p10, n10);
  mapsAt(ivec2(a.x, b.y), p01, n01);
  mapsAt(b, p11, n11);
  vec4 p = mix(mix(p00, p10, t.x), mix(p01, p11, t.x), t.y);
  vec3 n = mix(mix(n00, n10, t.x), mix(n01, n11, t.x), t.y);
  return relit(p, n, d);
}

vec4 relitParallax(ivec2 node, vec3 d) {
  ivec2 a, b;
  vec2 t;
  parallaxTexels(node, a, b, t);
  return relitBetween(a, b, t, d);
}

// parallax.glsl's marchColour: blend slot k's maps, bilinear at f, relit in its basis.
vec4 marchColour(int k, vec4 rect, vec2 f) {
  ivec2 a, b;
  vec2 t;
  bilinearTexels(rect, f, a, b, t);
  return relitBetween(a, b, t, k == 0 ? vLight0 : (k == 1 ? vLight1 : vLight2));
}

void main() {
  if (parallax && volumetric) {
    fragColor = volumeBlend();
    return;
  }
  if (parallax) {
    fragColor = vWeights.x * relitParallax(vNode0, vLight0)
              + vWeights.y * relitParallax(vNode1, vLight1)
              + vWeights.z * relitParallax(vNode2, vLight2);
    return;
  }
  fragColor = vWeights.x * relitTexel(vRect0, vLight0) + vWeights.y * relitTexel(vRect1, vLight1)
            + vWeights.z * relitTexel(vRect2, vLight2);
}
