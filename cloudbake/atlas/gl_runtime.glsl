#version 430
// The runtime's three-frame blend of one view on the GL (atlas/gl_runtime.py), the compute twin
// of atlas/runtime.reconstruct: plain, with parallax (the fixed point) and, with a spread map,
// volumetric, each written beside the last in `result`. The page's parallax.glsl is put in
// after the #version line; every read is bilinear on the texel centres of a frame's content
// (texelFetch, clamped to the rect), as numpy's bilinear reads the float atlas.
layout(local_size_x = 8, local_size_y = 8) in;
layout(rgba32f, binding = 0) uniform writeonly image2D result;  // (modes · n) × n, row 0 on top
uniform sampler2D colours;     // the three frames' content side by side, premultiplied, row 0 on top
uniform sampler2D depth_map;   // the same frames' depth, radii
uniform sampler2D spread_map;  // and spread, radii (read only when `volumetric`)
uniform vec4 rects[3];         // x, y (from the top), w, h of each frame's content, in texels
uniform float weights[3];
uniform mat3 frames[3];        // each frame's right, up, direction
uniform mat3 view_basis;       // the view's right, up, direction
uniform int size;              // the view's pixels across (the frames' content)
uniform int every;             // the pixels computed: every `every`-th of each row and column
uniform bool volumetric;

vec4 colourAt(vec4 rect, vec2 f) {
  ivec2 a, b;
  vec2 t;
  bilinearTexels(rect, f, a, b, t);
  vec4 top = mix(texelFetch(colours, a, 0), texelFetch(colours, ivec2(b.x, a.y), 0), t.x);
  vec4 bottom = mix(texelFetch(colours, ivec2(a.x, b.y), 0), texelFetch(colours, b, 0), t.x);
  return mix(top, bottom, t.y);
}

vec4 marchColour(int k, vec4 rect, vec2 f) {
  return colourAt(rect, f);
}

void main() {
  ivec2 at = ivec2(gl_GlobalInvocationID.xy);  // where in `result`: n = ⌈size / every⌉ across
  ivec2 pixel = every * at;                    // the view's pixel: column, row from the top
  if (pixel.x >= size || pixel.y >= size) {
    return;
  }
  int n = (size + every - 1) / every;
  float across = 2.0 / float(size);
  vec2 p = vec2(-1.0 + (float(pixel.x) + 0.5) * across, 1.0 - (float(pixel.y) + 0.5) * across);
  vec4 plain = vec4(0.0), shifted = vec4(0.0), volume = vec4(0.0);
  for (int k = 0; k < 3; ++k) {
    if (weights[k] == 0.0) {
      continue;
    }
    plain += weights[k] * texelFetch(colours, ivec2(rects[k].xy) + pixel, 0);
    vec2 f = parallaxCoords(depth_map, rects[k], frames[k], view_basis, p);
    shifted += weights[k] * colourAt(rects[k], f);
    if (volumetric) {
      volume += weights[k] * marchFrame(depth_map, spread_map, k, rects[k], frames[k],
                                        view_basis, p);
    }
  }
  imageStore(result, at, plain);
  imageStore(result, at + ivec2(n, 0), shifted);
  if (volumetric) {
    imageStore(result, at + ivec2(2 * n, 0), volume);
  }
}
