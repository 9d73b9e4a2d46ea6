// What the page's two impostor fragment shaders share (impostor.frag.glsl, sixway.frag.glsl;
// put after parallax.glsl, before either): the three frames from impostor.vert.glsl, the
// frame textures, and where a frame's texels lie once reprojected through the depth map.
uniform bool parallax;
uniform highp sampler2D depthMap;         // depth.exr's (or depth.png's) .r: radii
uniform bool volumetric;                  // with parallax: a spread map, marched as a volume
uniform highp sampler2D spreadMap;        // spread.exr's (or spread.png's) .r: radii
uniform highp sampler2D frameRects;       // as in impostor.vert.glsl
uniform highp sampler2D frameDirections;
uniform highp sampler2D frameUps;

in vec2 vUv;
flat in vec4 vRect0;
flat in vec4 vRect1;
flat in vec4 vRect2;
flat in vec3 vWeights;
flat in ivec2 vNode0;
flat in ivec2 vNode1;
flat in ivec2 vNode2;
flat in vec3 vViewRight;
flat in vec3 vViewUp;
flat in vec3 vViewDir;

out vec4 fragColor;

// The frame at grid `node`, reprojected into the view (parallax.glsl): the two corner texels
// a, b around this fragment's point in it and the bilinear fractions t between them.
void parallaxTexels(ivec2 node, out ivec2 a, out ivec2 b, out vec2 t) {
  vec4 rect = texelFetch(frameRects, node, 0);
  mat3 frame = frameBasis(texelFetch(frameDirections, node, 0).xyz,
                          texelFetch(frameUps, node, 0).xyz);
  vec2 f = parallaxCoords(depthMap, rect, frame, mat3(vViewRight, vViewUp, vViewDir),
                          2.0 * vUv - 1.0);
  bilinearTexels(rect, f, a, b, t);
}

// The frame at grid `node`, blend slot k (0..2), marched as a volume (parallax.glsl).
vec4 volumeFrame(int k, ivec2 node) {
  vec4 rect = texelFetch(frameRects, node, 0);
  mat3 frame = frameBasis(texelFetch(frameDirections, node, 0).xyz,
                          texelFetch(frameUps, node, 0).xyz);
  return marchFrame(depthMap, spreadMap, k, rect, frame, mat3(vViewRight, vViewUp, vViewDir),
                    2.0 * vUv - 1.0);
}

// The three frames marched and blended with their weights.
vec4 volumeBlend() {
  return vWeights.x * volumeFrame(0, vNode0) + vWeights.y * volumeFrame(1, vNode1)
       + vWeights.z * volumeFrame(2, vNode2);
}
