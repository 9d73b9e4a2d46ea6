// One cloud record (manifest.js) → a three.js mesh drawn with impostor.*.glsl, or, for a
// six-way bake, impostor.vert.glsl and sixway.frag.glsl (relit by the page's sun, sun.js).
import * as THREE from "three";
import { shaderSource } from "./shaders.js";

function frameTexture(values, cols, rows) {
  const texture = new THREE.DataTexture(values, cols, rows, THREE.RGBAFormat, THREE.FloatType);
  texture.minFilter = texture.magFilter = THREE.NearestFilter;
  texture.needsUpdate = true;
  return texture;
}

// The six-way maps' uniforms; the sun's (towardsSun, lightColour) are set by sun.js.
function sixwayUniforms(cloud, maps) {
  return {
    positive: { value: maps.positive },
    negative: { value: maps.negative },
    straightAlpha: { value: cloud.sixway.straight },
    lightColour: { value: new THREE.Vector3(1, 1, 1) },
    ambient: { value: cloud.sixway.ambient },
    exposure: { value: cloud.sixway.exposure },
  };
}

// The depth map's uniforms (parallax.glsl): null without one (the plain blend).
// With depth.spread (a texture: spread.exr's or spread.png's), volumetric parallax.
function depthUniforms(depth) {
  return {
    parallax: { value: Boolean(depth) },
    depthMap: { value: depth?.texture ?? null },
    depthCode: { value: new THREE.Vector2(...(depth?.png ? [2, -1] : [1, 0])) },
    volumetric: { value: Boolean(depth?.spread) },
    spreadMap: { value: depth?.spread ?? null },
  };
}

// maps: { positive, negative } textures of a six-way bake, or null; depth: { texture, png,
// spread } of a bake with a depth map (spread: its spread map's texture, or null), or null.
export async function impostorMesh(cloud, atlas, constants, maps = null, depth = null) {
  const relit = Boolean(maps && cloud.sixway);
  const material = new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3,
    vertexShader: await shaderSource("impostor.vert.glsl"),
    fragmentShader: await shaderSource("parallax.glsl") + await shaderSource("frames.frag.glsl")
      + await shaderSource(relit ? "sixway.frag.glsl" : "impostor.frag.glsl"),
    uniforms: {
      centre: { value: new THREE.Vector3(...cloud.centre) },
      radius: { value: cloud.radius },
      layoutKind: { value: cloud.kind },
      swapXZ: { value: cloud.swapXZ },
      grid: { value: new THREE.Vector2(cloud.cols, cloud.rows) },
      atlasSize: { value: new THREE.Vector2(...cloud.atlasSize) },
      frameRects: { value: frameTexture(cloud.rects, cloud.cols, cloud.rows) },
      frameDirections: { value: frameTexture(cloud.directions, cloud.cols, cloud.rows) },
      frameUps: { value: frameTexture(cloud.ups, cloud.cols, cloud.rows) },
      towardsSun: { value: new THREE.Vector3(0, 1, 0) },
      upFallbackCos: { value: constants.up_fallback_cos },
      fallbackUp: { value: new THREE.Vector3(...constants.fallback_up) },
      atlas: { value: atlas },
      srgbEncoded: { value: cloud.srgb },
      straightAlpha: { value: cloud.straight },
      ...(relit ? sixwayUniforms(cloud, maps) : {}),
      ...depthUniforms(depth),
    },
    // Premultiplied alpha, back to front (SkyWorks's drawing rules).
    transparent: true,
    blending: THREE.CustomBlending,
    blendEquation: THREE.AddEquation,
    blendSrc: THREE.OneFactor,
    blendDst: THREE.OneMinusSrcAlphaFactor,
    blendSrcAlpha: THREE.OneFactor,
    blendDstAlpha: THREE.OneMinusSrcAlphaFactor,
    depthTest: false,
    depthWrite: false,
  });
  const mesh = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), material);
  mesh.frustumCulled = false;  // the quad moves in the vertex shader; culled by sphere below
  mesh.userData.cloud = cloud;
  mesh.userData.relit = relit;
  return mesh;
}
