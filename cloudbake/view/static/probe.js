// An impostor exactly as the page draws it, read back as floats (the conformance test):
// the cloud's mesh alone, seen along `direction` by an orthographic camera that the quad
// fills, into a content × content RGBA32F target cleared to `background` (premultiplied
// linear RGBA); rows top first.
import * as THREE from "three";

export function probeImpostor(renderer, mesh, direction, fallback, background = [0, 0, 0, 0]) {
  const cloud = mesh.userData.cloud;
  const d = new THREE.Vector3(...direction).normalize();
  const r = cloud.radius;
  const camera = new THREE.OrthographicCamera(-r, r, r, -r, r, 3 * r);
  const centre = new THREE.Vector3(...cloud.centre);
  camera.position.copy(centre).addScaledVector(d, 2 * r);
  const reference = Math.abs(d.y) > fallback.cos ? new THREE.Vector3(...fallback.up)
    : new THREE.Vector3(0, 1, 0);
  camera.up.copy(reference).addScaledVector(d, -reference.dot(d)).normalize();
  camera.lookAt(centre);
  camera.updateMatrixWorld();
  const n = cloud.content;
  const target = new THREE.WebGLRenderTarget(n, n, { type: THREE.FloatType, depthBuffer: false });
  const scene = new THREE.Scene();
  const parent = mesh.parent;
  scene.add(mesh);
  renderer.setRenderTarget(target);
  // three premultiplies the clear colour by its alpha (premultipliedAlpha), so give it straight.
  const a = background[3];
  const straight = background.slice(0, 3).map((c) => (a > 0 ? c / a : 0));
  renderer.setClearColor(new THREE.Color().setRGB(...straight, THREE.NoColorSpace), a);
  renderer.clear();
  renderer.render(scene, camera);
  const pixels = new Float32Array(n * n * 4);
  renderer.readRenderTargetPixels(target, 0, 0, n, n, pixels);
  renderer.setRenderTarget(null);
  target.dispose();
  parent?.add(mesh);
  const rows = new Float32Array(n * n * 4);
  for (let y = 0; y < n; y++) rows.set(pixels.subarray((n - 1 - y) * n * 4, (n - y) * n * 4), y * n * 4);
  return { size: n, pixels: Array.from(rows) };
}
