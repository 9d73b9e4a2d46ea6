// The overlay: frame rate, camera position, the sun (sun.js) or why there is none, and for
// the cloud under the cursor its frames and weights (blend.js, the manifest's rule). Its
// numbers are also on the element's dataset.
import * as THREE from "three";
import { blendFrames } from "./blend.js";

// Reused by every pick: nothing is allocated per cloud or per frame.
const ndc = new THREE.Vector2();
const ray = new THREE.Raycaster();
const sphere = new THREE.Sphere();
const hit = new THREE.Vector3();

// The nearest cloud whose bounding sphere the ray through pixel `mouse` hits.
export function pickCloud(meshes, camera, mouse, size) {
  if (!mouse) return null;
  ndc.set((2 * mouse[0]) / size[0] - 1, 1 - (2 * mouse[1]) / size[1]);
  ray.setFromCamera(ndc, camera);
  let best = null;
  let bestDistance = Infinity;
  for (const mesh of meshes) {
    const cloud = mesh.userData.cloud;
    sphere.center.fromArray(cloud.centre);
    sphere.radius = cloud.radius;
    const distance = ray.ray.intersectSphere(sphere, hit) ? hit.distanceTo(ray.ray.origin)
      : Infinity;
    if (distance < bestDistance) [best, bestDistance] = [cloud, distance];
  }
  return best;
}

export class Overlay {
  constructor(element) {
    this.element = element;
    this.frames = [];
  }

  fps(now) {
    this.frames.push(now);
    while (this.frames.length && now - this.frames[0] > 1000) this.frames.shift();
    return this.frames.length;
  }

  show(now, position, cloud, sunLine) {
    const fps = this.fps(now);
    const lines = [`${fps} fps`, `eye ${position.map((v) => v.toFixed(1)).join(", ")}`, sunLine];
    const data = this.element.dataset;
    data.fps = fps;
    data.eye = JSON.stringify(position);
    data.sun = sunLine;
    if (cloud) {
      const toEye = position.map((p, i) => p - cloud.centre[i]);
      const { frames, weights } = blendFrames(cloud, toEye);
      lines.push(`${cloud.name} (${cloud.layout})`);
      frames.forEach((f, i) => {
        if (weights[i] > 0) lines.push(`  frame c${f[0]} r${f[1]}  weight ${weights[i].toFixed(3)}`);
      });
      data.cloud = cloud.name;
      data.blend = JSON.stringify({ frames, weights });
    } else {
      delete data.cloud;
      delete data.blend;
    }
    this.element.textContent = lines.join("\n");
  }
}
