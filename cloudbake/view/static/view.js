// Drawing one frame: the sky, then the impostors back to front by distance, frustum-culled by
// their bounding spheres (SkyWorks's drawing rules), in linear light into a half-float
// target; then output.frag.glsl encodes it to the sRGB canvas.
import * as THREE from "three";
import { shaderSource } from "./shaders.js";
import { fullscreenGeometry, updateSky } from "./sky.js";

export class View {
  constructor(renderer, camera, sky, impostors) {
    this.renderer = renderer;
    this.camera = camera;
    this.sky = sky;
    this.impostors = impostors;
    this.scene = new THREE.Scene();
    this.scene.add(sky, ...impostors);
    this.frustum = new THREE.Frustum();
    this.viewProjection = new THREE.Matrix4();
    // One bounding sphere per cloud, made once: the frame loop only reads them.
    this.byDistance = impostors.map((mesh, index) => ({
      mesh, index, distance: 0,
      sphere: new THREE.Sphere(new THREE.Vector3(...mesh.userData.cloud.centre),
        mesh.userData.cloud.radius),
    }));
    this.target = null;
  }

  async prepare() {
    this.output = new THREE.Mesh(fullscreenGeometry(), new THREE.RawShaderMaterial({
      glslVersion: THREE.GLSL3,
      vertexShader: await shaderSource("fullscreen.vert.glsl"),
      fragmentShader: await shaderSource("output.frag.glsl"),
      uniforms: { scene: { value: null } },
      depthTest: false,
      depthWrite: false,
    }));
    this.output.frustumCulled = false;
    this.outputScene = new THREE.Scene().add(this.output);
    this.outputCamera = new THREE.OrthographicCamera();
  }

  resize(width, height) {
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    this.target?.dispose();
    this.target = new THREE.WebGLRenderTarget(width, height, { type: THREE.HalfFloatType });
    this.output.material.uniforms.scene.value = this.target.texture;
  }

  order() {
    const eye = this.camera.position;
    this.frustum.setFromProjectionMatrix(this.viewProjection.multiplyMatrices(
      this.camera.projectionMatrix, this.camera.matrixWorldInverse));
    for (const item of this.byDistance) {
      item.mesh.visible = this.frustum.intersectsSphere(item.sphere);
      item.distance = item.sphere.center.distanceToSquared(eye);
    }
    // Farthest first; equal distances in the clouds' order.
    this.byDistance.sort((a, b) => b.distance - a.distance || a.index - b.index);
    this.byDistance.forEach((item, i) => { item.mesh.renderOrder = i; });
  }

  // What the last frame drew, in order (reported to the headless driver).
  get drawn() {
    return this.byDistance.filter((item) => item.mesh.visible)
      .map((item) => item.mesh.userData.cloud.name);
  }

  draw() {
    updateSky(this.sky, this.camera);
    this.order();
    this.renderer.setRenderTarget(this.target);
    this.renderer.setClearColor(0x000000, 0);
    this.renderer.clear();
    this.renderer.render(this.scene, this.camera);
    this.renderer.setRenderTarget(null);
    this.renderer.render(this.outputScene, this.outputCamera);
  }

  dispose() {
    this.target?.dispose();
    this.output.geometry.dispose();
    this.output.material.dispose();
  }
}
