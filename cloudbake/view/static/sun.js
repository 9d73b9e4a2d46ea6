// The sun of a six-way bake (README, "Looking at a bake"): azimuth in degrees on the compass
// of baked space (0 = north = −Z, 90 = east = +X, clockwise seen from above) and elevation
// above the horizon (−90 … 90); the light comes from there, travelling towards the clouds.
// Its colour × intensity is the light colour of the six-way formula. Keys: J / L turn it by
// SUN_STEP_DEG, I / K raise and lower it; the panel holds sliders and a colour picker.
import * as THREE from "three";

export const SUN_STEP_DEG = 5;
const RAD = Math.PI / 180;
const KEYS = { KeyJ: [-1, 0], KeyL: [1, 0], KeyI: [0, 1], KeyK: [0, -1] };

// Unit world direction towards the sun.
export function towardsSun(azimuth, elevation) {
  const [a, e] = [azimuth * RAD, elevation * RAD];
  return [Math.cos(e) * Math.sin(a), Math.sin(e), -Math.cos(e) * Math.cos(a)];
}

// The bake's own first light (manifest `lights`, its travel direction and colour) as a sun.
export function bakeSun(lights) {
  const light = lights?.[0];
  if (!light) return { azimuth: 0, elevation: 45, colour: [1, 1, 1] };
  const [x, y, z] = light.direction.map((v) => -v / Math.hypot(...light.direction));
  const azimuth = (Math.atan2(x, -z) / RAD + 360) % 360;
  return { azimuth, elevation: Math.asin(Math.max(-1, Math.min(1, y))) / RAD,
    colour: [...light.color] };
}

export class Sun {
  constructor(meshes, start) {
    this.meshes = meshes.filter((m) => m.userData.relit);
    this.listeners = [];
    this.value = { azimuth: 0, elevation: 45, colour: [1, 1, 1], intensity: 1 };
    this.set(start);
  }

  get relightable() {
    return this.meshes.length > 0;
  }

  set(change = {}) {
    const v = { ...this.value, ...change };
    v.azimuth = ((v.azimuth % 360) + 360) % 360;
    v.elevation = Math.max(-90, Math.min(90, v.elevation));
    v.intensity = Math.max(0, v.intensity);
    this.value = v;
    const towards = new THREE.Vector3(...towardsSun(v.azimuth, v.elevation));
    for (const mesh of this.meshes) {
      const u = mesh.material.uniforms;
      u.towardsSun.value.copy(towards);
      const scale = v.intensity * mesh.userData.cloud.sixway.valueScale;
      u.lightColour.value.set(...v.colour.map((c) => c * scale));
    }
    this.listeners.forEach((f) => f(this.state()));
    return this.state();
  }

  state() {
    return { ...this.value, colour: [...this.value.colour],
      towards: towardsSun(this.value.azimuth, this.value.elevation) };
  }

  line() {
    const { azimuth, elevation, intensity } = this.value;
    return `sun az ${azimuth.toFixed(0)}° el ${elevation.toFixed(0)}° × ${intensity.toFixed(2)}`
      + "  (J/L, I/K)";
  }

  key(event) {
    if (!(event.code in KEYS)) return;
    const [da, de] = KEYS[event.code];
    this.set({ azimuth: this.value.azimuth + da * SUN_STEP_DEG,
      elevation: this.value.elevation + de * SUN_STEP_DEG });
  }
}

const srgbDecode = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
const srgbEncode = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055);

function hex(colour) {
  const peak = Math.max(1, ...colour);
  return "#" + colour.map((c) => Math.round(255 * srgbEncode(Math.max(0, c) / peak))
    .toString(16).padStart(2, "0")).join("");
}

// The panel's sliders and colour picker (`element`, built here), kept in step with the sun;
// the function it returns removes the panel's listeners.
export function sunPanel(element, sun) {
  const rows = [
    ["azimuth", "azimuth °", 0, 360, 1],
    ["elevation", "elevation °", -90, 90, 1],
    ["intensity", "intensity", 0, 4, 0.05],
  ];
  const inputs = {};
  const listening = [];
  for (const [key, label, min, max, step] of rows) {
    const row = element.appendChild(document.createElement("label"));
    row.append(label + " ");
    const input = row.appendChild(document.createElement("input"));
    Object.assign(input, { type: "range", min, max, step, name: key });
    listening.push([input, () => sun.set({ [key]: Number(input.value) })]);
    inputs[key] = input;
  }
  const row = element.appendChild(document.createElement("label"));
  row.append("colour ");
  const picker = row.appendChild(document.createElement("input"));
  Object.assign(picker, { type: "color", name: "colour" });
  listening.push([picker, () => {
    const channels = [1, 3, 5].map((i) => parseInt(picker.value.slice(i, i + 2), 16) / 255);
    sun.set({ colour: channels.map(srgbDecode) });
  }]);
  for (const [input, listener] of listening) input.addEventListener("input", listener);
  const show = (state) => {
    for (const key of Object.keys(inputs)) inputs[key].value = state[key];
    picker.value = hex(state.colour);
  };
  sun.listeners.push(show);
  show(sun.state());
  element.hidden = false;
  return () => {
    for (const [input, listener] of listening) input.removeEventListener("input", listener);
    sun.listeners.splice(sun.listeners.indexOf(show), 1);
  };
}
