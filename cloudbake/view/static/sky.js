// The skybox: /sky.rgba (six faces side by side, RGBA8) on a full-screen pass (sky.frag.glsl).
import * as THREE from "three";
import { fetchOk } from "./fetch.js";
import { shaderSource } from "./shaders.js";

export function fullscreenGeometry() {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute("position", new THREE.Float32BufferAttribute([-1, -1, 0, 3, -1, 0, -1, 3, 0], 3));
  return geometry;
}

export async function skyMesh(scene) {
  const response = await fetchOk(`/${scene.sky.url}`, "skybox");
  const size = scene.sky.size;
  const pixels = new Uint8Array(await response.arrayBuffer());
  const faces = new THREE.DataTexture(pixels, 6 * size, size, THREE.RGBAFormat);
  faces.flipY = false;
  faces.minFilter = faces.magFilter = THREE.LinearFilter;
  faces.needsUpdate = true;
  const material = new THREE.RawShaderMaterial({
    glslVersion: THREE.GLSL3,
    vertexShader: await shaderSource("fullscreen.vert.glsl"),
    fragmentShader: await shaderSource("sky.frag.glsl"),
    uniforms: {
      faces: { value: faces },
      faceSize: { value: size },
      inverseViewProjection: { value: new THREE.Matrix4() },
    },
    depthTest: false,
    depthWrite: false,
  });
  const mesh = new THREE.Mesh(fullscreenGeometry(), material);
  mesh.frustumCulled = false;
  mesh.renderOrder = -1;
  return mesh;
}

const rotation = new THREE.Matrix4();  // reused by every frame

// The view ray of each pixel depends only on the camera's rotation and projection.
export function updateSky(mesh, camera) {
  rotation.extractRotation(camera.matrixWorldInverse);
  mesh.material.uniforms.inverseViewProjection.value
    .multiplyMatrices(camera.projectionMatrix, rotation).invert();
}
