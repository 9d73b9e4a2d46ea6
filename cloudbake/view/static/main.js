// Boots the page: /scene.json → manifests, atlases, sky → the view, camera, input, overlay.
// URL parameters: eye=X,Y,Z target=X,Y,Z fov=DEG (degrees, vertical); sun=AZ,EL (degrees,
// sun.js) the first sun of a six-way bake (otherwise the bake's own first light); still=1
// draws only on request (headless screenshots); step=fixed advances 1/60 s per frame.
// window.cloudbake reports the state to the headless driver (cloudbake/view/browser.py).
import * as THREE from "three";
import { FirstPersonCamera } from "./camera.js";
import { Controls } from "./controls.js";
import { atlasTexture } from "./atlas.js";
import { blendFrames } from "./blend.js";
import { fetchOk } from "./fetch.js";
import { impostorMesh } from "./impostor.js";
import { cloudRecords } from "./manifest.js";
import { Overlay, pickCloud } from "./overlay.js";
import { probeImpostor } from "./probe.js";
import { skyMesh } from "./sky.js";
import { Sun, bakeSun, sunPanel } from "./sun.js";
import { compressedTexture, disposeLoaders, pickFormat } from "./textures.js";
import { View } from "./view.js";

const api = window.cloudbake;  // made by index.html, so that a module error is reported too

// The texture at url: the plain image (atlas.js), or the --texture `format` (textures.js)
// with `levels` levels; what was loaded, and how, is kept for window.cloudbake.textures.
async function checkedTexture(url, renderer, loaded, format = null, levels = 1) {
  const texture = format ? await compressedTexture(`/${url}`, format, renderer, levels)
    : await atlasTexture(`/${url}`);
  const { width, height } = texture.image;
  const maxTextureSize = renderer.capabilities.maxTextureSize;
  if (Math.max(width, height) > maxTextureSize) {
    // three.js would shrink it, and every frame rect would then be wrong.
    throw new Error(`/${url}: ${width} × ${height} is over this GPU's texture limit `
      + `(${maxTextureSize}); bake with a smaller --max-atlas`);
  }
  const plain = url.endsWith(".exr") ? { name: "exr", loader: "EXRLoader" }
    : { name: "png", loader: "createImageBitmap" };
  loaded.push({ url: `/${url}`, ...(texture.userData.loaded ?? plain) });
  return texture;
}

// The meshes, the lights of the first manifest (the sun's default) and the textures loaded.
async function loadImpostors(scene, renderer) {
  const meshes = [];
  const loaded = [];
  let lights = null;
  for (const entry of scene.atlases) {
    const manifest = await (await fetchOk(`/${entry.manifest}`, "manifest")).json();
    lights ??= manifest.cloudbake.lights;
    const format = pickFormat(entry, scene.texture, renderer);
    const files = format ? entry.textures[format] : entry;
    const levels = manifest.cloudbake.textures?.clean_levels;
    const load = (url) => checkedTexture(url, renderer, loaded, format, levels);
    const atlas = await load(files.image);
    const [positive, negative] = files.sixway
      ? await Promise.all(files.sixway.map(load)) : [null, null];
    const maps = positive && { positive, negative };
    const depth = entry.depth && { texture: await checkedTexture(entry.depth, renderer, loaded),
      png: entry.depth.endsWith(".png"),
      spread: entry.spread ? await checkedTexture(entry.spread, renderer, loaded) : null };
    for (const cloud of cloudRecords(manifest, files.image, files.sixway?.[0])) {
      meshes.push(await impostorMesh(cloud, atlas, scene, maps, depth));
    }
  }
  return { meshes, lights, loaded };
}

function angles(text) {
  const values = text?.split(",").map(Number);
  return values?.length === 2 && values.every(Number.isFinite)
    ? { azimuth: values[0], elevation: values[1] } : {};
}

const NO_SUN = "no sun control: this bake has no six-way maps (bake it with --maps six-way)";

function vector(text) {
  const values = text?.split(",").map(Number);
  return values?.length === 3 && values.every(Number.isFinite) ? values : null;
}

// Without eye= and target=: back from the clouds' middle along +Z, a little above, facing it.
function startCamera(meshes, params) {
  const clouds = meshes.map((m) => m.userData.cloud);
  const middle = [0, 1, 2].map((i) => clouds.reduce((s, c) => s + c.centre[i], 0) / clouds.length);
  const extent = Math.max(...clouds.map((c) =>
    Math.hypot(...c.centre.map((v, i) => v - middle[i])) + c.radius));
  const eye = vector(params.get("eye")) ?? [middle[0], middle[1] + 0.5 * extent, middle[2] + 2.5 * extent];
  const camera = new FirstPersonCamera(eye);
  camera.lookAt(vector(params.get("target")) ?? middle);
  return { camera, speed: extent / 4 };
}

function fail(error) {
  const message = `cloudbake view: ${error.message ?? error}`;
  const box = document.getElementById("error");
  box.textContent = message;
  box.hidden = false;
  console.error(message);
  api.state = "error";
  api.error = message;
}

async function boot() {
  const params = new URLSearchParams(location.search);
  const scene = await (await fetchOk("/scene.json", "scene")).json();
  const canvas = document.getElementById("view");
  const still = params.get("still") === "1";
  // Kept after a still frame is drawn, for the screenshot.
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, alpha: false,
    preserveDrawingBuffer: still });
  renderer.autoClear = false;
  const { meshes, lights, loaded } = await loadImpostors(scene, renderer);
  const sun = new Sun(meshes, { ...bakeSun(lights), ...angles(params.get("sun")) });
  const sunKey = (e) => sun.key(e);
  window.addEventListener("keydown", sunKey);
  const closePanel = sun.relightable && !still ? sunPanel(document.getElementById("sun"), sun)
    : () => {};
  const { camera: firstPerson, speed } = startCamera(meshes, params);
  const camera = new THREE.PerspectiveCamera(Number(params.get("fov") ?? 60), 1, 1, 1e7);
  const view = new View(renderer, camera, await skyMesh(scene), meshes);
  await view.prepare();
  const controls = new Controls(canvas, firstPerson, speed);
  const overlay = new Overlay(document.getElementById("overlay"));
  const resize = () => view.resize(innerWidth, innerHeight);
  window.addEventListener("resize", resize);
  resize();

  const frame = (now, seconds) => {
    controls.update(seconds);
    firstPerson.apply(camera);
    view.draw();
    const size = [innerWidth, innerHeight];
    overlay.show(now, firstPerson.position, pickCloud(meshes, camera, controls.mouse, size),
      sun.relightable ? sun.line() : NO_SUN);
    api.frames += 1;
  };
  const fallback = { cos: scene.up_fallback_cos, up: scene.fallback_up };
  let looping = null;  // the pending animation frame; null once disposed (or still)
  Object.assign(api, {
    clouds: meshes.map((m) => m.userData.cloud.name),
    textures: loaded,
    speed,
    drawn: () => view.drawn,
    blend: (index, direction) => blendFrames(meshes[index].userData.cloud, direction),
    camera: () => ({ position: [...firstPerson.position], yaw: firstPerson.yaw, pitch: firstPerson.pitch,
      forward: firstPerson.forward() }),
    renderOnce: () => frame(performance.now(), 0),
    relightable: sun.relightable,
    sun: () => sun.state(),
    setSun: (change) => sun.set(change),
    probe: (index, direction, background) =>
      probeImpostor(renderer, meshes[index], direction, fallback, background),
    // Stop drawing and remove every listener the page added (three.js's dispose pattern).
    dispose: () => {
      cancelAnimationFrame(looping);
      looping = null;
      controls.dispose();
      window.removeEventListener("keydown", sunKey);
      window.removeEventListener("resize", resize);
      closePanel();
      view.dispose();
      renderer.dispose();  // and three.js's own listeners on the canvas
      disposeLoaders();
      api.state = "disposed";
    },
  });
  api.state = "ready";
  if (still) {
    document.getElementById("overlay").hidden = true;  // a clean picture
    api.renderOnce();
    return;
  }
  const fixed = params.get("step") === "fixed";
  let last = performance.now();
  const loop = (now) => {
    frame(now, fixed ? 1 / 60 : Math.min(0.1, (now - last) / 1000));
    last = now;
    if (looping !== null) looping = requestAnimationFrame(loop);
  };
  looping = requestAnimationFrame(loop);
}

boot().catch(fail);
