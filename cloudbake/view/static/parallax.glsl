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
