// Parallax blending, the twin of cloudbake/atlas/parallax.py (spec/impostors.md, "Depth and
// parallax blending"): a frame reprojected into the target view through its depth map, by
// IMP's virtual-plane step and parallax shift (xraxra/IMP, ImposterCommon.cginc) iterated
// as a fixed point z_(k+1) = depth(x_f(z_k)) from z_0 = 0, PARALLAX_STEPS times. Every read
// is bilinear on the texel centres of the frame's content rect (texelFetch: no filtering
// of encoded values, no read past the rect). Prepended to the fragment shaders that use it.
precision highp float;
precision highp int;

const int PARALLAX_STEPS = 2;
const float PARALLAX_MIN_COSINE = 1e-3;

// The four texels around frame coordinates f ∈ [−1, 1]² (y up) of `rect` (x, y from the top,
// w, h, in texels) and the bilinear fractions between them, clamped to the rect.
void bilinearTexels(vec4 rect, vec2 f, out ivec2 t00, out ivec2 t11, out vec2 fraction) {
  vec2 size = rect.zw;
  vec2 p = clamp(vec2((f.x + 1.0) * 0.5 * size.x - 0.5, (1.0 - f.y) * 0.5 * size.y - 0.5),
                 vec2(0.0), size - 1.0);
  ivec2 i0 = min(ivec2(floor(p)), max(ivec2(size) - 2, ivec2(0)));
  fraction = p - vec2(i0);
  t00 = ivec2(rect.xy) + i0;
  t11 = min(t00 + 1, ivec2(rect.xy + size) - 1);
}

// depthCode: (scale, offset) from the map's value to radii: (1, 0) for depth.exr, (2, −1) for
// depth.png's codes read as 0..1.
uniform vec2 depthCode;

float depthAt(highp sampler2D depthMap, vec4 rect, vec2 f) {
  ivec2 a, b;
  vec2 t;
  bilinearTexels(rect, f, a, b, t);
  float top = mix(texelFetch(depthMap, a, 0).r, texelFetch(depthMap, ivec2(b.x, a.y), 0).r, t.x);
  float bottom = mix(texelFetch(depthMap, ivec2(a.x, b.y), 0).r, texelFetch(depthMap, b, 0).r, t.x);
  return mix(top, bottom, t.y) * depthCode.x + depthCode.y;
}

// Frame coordinates at which the frame (basis right_f, up_f, d_f) shows what the target
// view's pixel p (radii, in its basis right_v, up_v, v) sees.
vec2 parallaxCoords(highp sampler2D depthMap, vec4 rect, mat3 frame, mat3 view, vec2 p) {
  vec3 onPlane = p.x * view[0] + p.y * view[1];
  vec2 planar = vec2(dot(frame[0], onPlane), dot(frame[1], onPlane));
  float height = dot(frame[2], onPlane);
  vec2 slope = vec2(dot(frame[0], view[2]), dot(frame[1], view[2]));
  float cosine = max(dot(frame[2], view[2]), PARALLAX_MIN_COSINE);
  float z = 0.0;
  for (int k = 0; k < PARALLAX_STEPS; k++) {
    z = depthAt(depthMap, rect, planar + slope * ((z - height) / cosine));
  }
  return planar + slope * ((z - height) / cosine);
}

// A frame's basis from its recorded direction (cloud → viewer) and up: right, up, direction
// (views/camera.view_basis).
mat3 frameBasis(vec3 direction, vec3 up) {
  vec3 d = normalize(direction);
  vec3 right = normalize(cross(up, d));
  return mat3(right, cross(d, right), d);
}

// Volumetric parallax (--maps spread), the twin of atlas/parallax.marched: each texel's optical
// depth τ = −ln(1 − α) spread along d_f as a normal of the depth map's mean and the spread
// map's σ, marched front to back along the pixel's ray over its chord of the bounding sphere
// in MARCH_STEPS equal steps of depth; a step takes the share of the texel's τ within it (erf;
// the first step reaches to +∞, the last to −∞) and the texel's straight colour.
const int MARCH_STEPS = 16;
const float MARCH_OPAQUE = 0.999;

// The premultiplied colour of frame `k` (0..2 of the blend) at frame coordinates f of `rect`:
// defined by the shader this file is put before (the atlas, or the six-way maps relit).
vec4 marchColour(int k, vec4 rect, vec2 f);

// Abramowitz & Stegun 7.1.26 (|error| ≤ 1.5e-7), as atlas/parallax.erf.
float erfApprox(float x) {
  float t = 1.0 / (1.0 + 0.3275911 * abs(x));
  float poly = ((((1.061405429 * t - 1.453152027) * t + 1.421413741) * t - 0.284496736) * t
                + 0.254829592) * t;
  return sign(x) * (1.0 - poly * exp(-x * x));
}

// The depth map's and the spread map's values at f (bilinear on the rect's texel centres).
vec2 depthSpreadAt(highp sampler2D depthMap, highp sampler2D spreadMap, vec4 rect, vec2 f) {
  ivec2 a, b;
  vec2 t;
  bilinearTexels(rect, f, a, b, t);
  vec2 top = mix(vec2(texelFetch(depthMap, a, 0).r, texelFetch(spreadMap, a, 0).r),
                 vec2(texelFetch(depthMap, ivec2(b.x, a.y), 0).r,
                      texelFetch(spreadMap, ivec2(b.x, a.y), 0).r), t.x);
  vec2 bottom = mix(vec2(texelFetch(depthMap, ivec2(a.x, b.y), 0).r,
                         texelFetch(spreadMap, ivec2(a.x, b.y), 0).r),
                    vec2(texelFetch(depthMap, b, 0).r, texelFetch(spreadMap, b, 0).r), t.x);
  vec2 v = mix(top, bottom, t.y);
  return vec2(v.x * depthCode.x + depthCode.y, v.y);
}

// Frame k (basis right_f, up_f, d_f; content `rect`) seen as a volume by the target view's
// pixel p (radii, in its basis right_v, up_v, v): premultiplied RGBA.
vec4 marchFrame(highp sampler2D depthMap, highp sampler2D spreadMap, int k, vec4 rect,
                mat3 frame, mat3 view, vec2 p) {
  vec3 onPlane = p.x * view[0] + p.y * view[1];
  vec2 planar = vec2(dot(frame[0], onPlane), dot(frame[1], onPlane));
  float height = dot(frame[2], onPlane);
  vec2 slope = vec2(dot(frame[0], view[2]), dot(frame[1], view[2]));
  float cosine = max(dot(frame[2], view[2]), PARALLAX_MIN_COSINE);
  float half_ = sqrt(max(1.0 - dot(p, p), 0.0)) * cosine;
  float near = min(height + half_, 1.0);
  float far = max(height - half_, -1.0);
  float step_ = max(near - far, 0.0) / float(MARCH_STEPS);
  float transmittance = 1.0;
  vec3 colour = vec3(0.0);
  for (int i = 0; i < MARCH_STEPS; i++) {
    float z = near - (float(i) + 0.5) * step_;
    vec2 f = planar + slope * ((z - height) / cosine);
    vec4 texel = marchColour(k, rect, f);
    vec2 ms = depthSpreadAt(depthMap, spreadMap, rect, f);
    float scale = sqrt(2.0) * max(ms.y, 1e-6);
    float upper = i == 0 ? 1.0 : erfApprox((z + 0.5 * step_ - ms.x) / scale);
    float lower = i == MARCH_STEPS - 1 ? -1.0 : erfApprox((z - 0.5 * step_ - ms.x) / scale);
    float share = 0.5 * (upper - lower);
    float alpha = clamp(texel.a, 0.0, MARCH_OPAQUE);
    float absorbed = 1.0 - pow(1.0 - alpha, share);
    colour += transmittance * absorbed * (texel.rgb / max(texel.a, 1e-6));
    transmittance *= 1.0 - absorbed;
  }
  return vec4(colour, 1.0 - transmittance);
}
