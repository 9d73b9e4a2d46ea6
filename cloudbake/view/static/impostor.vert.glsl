// An impostor: a camera-facing quad through the cloud's centre, 2 radii across, oriented as
// the bake oriented its frames (views/camera.py: up = world up projected onto the view
// plane, a fallback near ±Y). The three frames and weights of the manifest's layout.blend
// rule are chosen here, once per cloud, from the direction cloud → eye; so is, for six-way
// relighting (sixway.frag.glsl), the direction towards the sun in each frame's own basis; for
// parallax (parallax.glsl), the frames' nodes and the quad's own basis.
precision highp float;
precision highp int;

in vec3 position;  // quad corner: x, y in {-1, 1}

uniform mat4 viewMatrix;
uniform mat4 projectionMatrix;
uniform vec3 cameraPosition;

uniform vec3 centre;
uniform float radius;
uniform int layoutKind;      // 0 hemi-octahedral, 1 octahedral, 2 latlong, 3 explicit
uniform bool swapXZ;         // convention "godot"
uniform ivec2 grid;          // cols, rows
uniform vec2 atlasSize;      // texels
uniform highp sampler2D frameRects;       // (cols × rows) RGBA32F: x, y, w, h (y from the top)
uniform highp sampler2D frameDirections;  // (cols × rows) RGBA32F: the explicit layout's
uniform highp sampler2D frameUps;         // (cols × rows) RGBA32F: each frame's up
uniform float upFallbackCos;
uniform vec3 fallbackUp;
uniform vec3 towardsSun;     // unit, world space (six-way bakes only)

out vec2 vUv;
flat out vec4 vRect0;
flat out vec4 vRect1;
flat out vec4 vRect2;
flat out vec3 vWeights;
flat out vec3 vLight0;       // towardsSun in frame n's basis: x right, y up, z back
flat out vec3 vLight1;
flat out vec3 vLight2;
flat out ivec2 vNode0;       // the three frames' (col, row), for parallax (parallax.glsl)
flat out ivec2 vNode1;
flat out ivec2 vNode2;
flat out vec3 vViewRight;    // the quad's basis: the target view's right, up, direction
flat out vec3 vViewUp;
flat out vec3 vViewDir;

const float PI = 3.141592653589793;
const float HEMI_MIN_Y = 0.001;

float signNZ(float x) { return x >= 0.0 ? 1.0 : -1.0; }

// The layouts' inverse rules (views/layouts.py, the manifest's frame_rule): continuous grid
// coordinates (col, row).
vec2 directionToGrid(vec3 d) {
  if (swapXZ) d = d.zyx;
  vec2 f;
  if (layoutKind == 2) {
    f = vec2(0.5 * (atan(d.z, d.x) / PI + 1.0), 0.5 - asin(clamp(d.y, -1.0, 1.0)) / PI);
  } else if (layoutKind == 1) {
    vec3 v = d / (abs(d.x) + abs(d.y) + abs(d.z));
    vec2 p = v.xz;
    if (v.y <= 0.0) p = vec2(signNZ(v.x) * (1.0 - abs(v.z)), signNZ(v.z) * (1.0 - abs(v.x)));
    f = 0.5 * p + 0.5;
  } else {
    vec3 v = normalize(vec3(d.x, max(d.y, HEMI_MIN_Y), d.z));
    v /= abs(v.x) + abs(v.y) + abs(v.z);
    f = 0.5 * vec2(v.x + v.z, v.x - v.z) + 0.5;
  }
  return clamp(f, 0.0, 1.0) * vec2(grid - 1);
}

ivec2 nearestListed(vec3 d) {
  int best = 0;
  float bestDot = -2.0;
  for (int k = 0; k < grid.x * grid.y; k++) {
    float c = dot(d, texelFetch(frameDirections, ivec2(k % grid.x, k / grid.x), 0).xyz);
    if (c > bestDot) { bestDot = c; best = k; }
  }
  return ivec2(best % grid.x, best / grid.x);
}

// The manifest's layout.blend: Amplify Impostors' triangle of the grid cell.
void blendFrames(vec3 d, out ivec2 n0, out ivec2 n1, out ivec2 n2, out vec3 w) {
  if (layoutKind == 3) {
    n0 = n1 = n2 = nearestListed(d);
    w = vec3(1.0, 0.0, 0.0);
    return;
  }
  vec2 g = directionToGrid(d);
  n0 = clamp(ivec2(floor(g)), ivec2(0), grid - 2);
  vec2 uv = g - vec2(n0);
  n1 = n0 + (uv.x > uv.y ? ivec2(1, 0) : ivec2(0, 1));
  n2 = n0 + 1;
  w = vec3(min(1.0 - uv.x, 1.0 - uv.y), abs(uv.x - uv.y), min(uv.x, uv.y));
}

vec4 rectUv(ivec2 node) {
  return texelFetch(frameRects, node, 0) / vec4(atlasSize, atlasSize);
}

// The frame's six-way basis (atlas/sixway.py): right = normalise(up × d), up = d × right,
// back = −d, with d its direction (cloud → viewer) and up its recorded up.
vec3 inFrameBasis(ivec2 node, vec3 v) {
  vec3 d = normalize(texelFetch(frameDirections, node, 0).xyz);
  vec3 right = normalize(cross(texelFetch(frameUps, node, 0).xyz, d));
  return vec3(dot(right, v), dot(cross(d, right), v), -dot(d, v));
}

void main() {
  vec3 d = normalize(cameraPosition - centre);
  vec3 reference = abs(d.y) > upFallbackCos ? fallbackUp : vec3(0.0, 1.0, 0.0);
  vec3 up = normalize(reference - dot(reference, d) * d);
  vec3 right = normalize(cross(up, d));
  up = cross(d, right);
  vec3 world = centre + radius * (position.x * right + position.y * up);
  gl_Position = projectionMatrix * viewMatrix * vec4(world, 1.0);
  vUv = 0.5 * position.xy + 0.5;

  ivec2 n0, n1, n2;
  blendFrames(d, n0, n1, n2, vWeights);
  vRect0 = rectUv(n0);
  vRect1 = rectUv(n1);
  vRect2 = rectUv(n2);
  vNode0 = n0;
  vNode1 = n1;
  vNode2 = n2;
  vViewRight = right;
  vViewUp = up;
  vViewDir = d;
  vLight0 = inFrameBasis(n0, towardsSun);
  vLight1 = inFrameBasis(n1, towardsSun);
  vLight2 = inFrameBasis(n2, towardsSun);
}
