// The manifest's layout.blend rule in JavaScript, for the overlay: which three frames and
// weights a view direction gets. Mirrors impostor.vert.glsl (and views/layouts.py).

const HEMI_MIN_Y = 0.001;
const signNZ = (x) => (x >= 0 ? 1 : -1);

function normalise([x, y, z]) {
  const n = Math.hypot(x, y, z);
  return [x / n, y / n, z / n];
}

function toGrid(cloud, direction) {
  let [x, y, z] = normalise(direction);
  if (cloud.swapXZ) [x, z] = [z, x];
  let f;
  if (cloud.layout === "latlong") {
    const az = Math.atan2(z, x);
    const el = Math.asin(Math.min(1, Math.max(-1, y)));
    f = [0.5 * (az / Math.PI + 1), 0.5 - el / Math.PI];
  } else if (cloud.layout === "octahedral") {
    const s = Math.abs(x) + Math.abs(y) + Math.abs(z);
    [x, y, z] = [x / s, y / s, z / s];
    let p = [x, z];
    if (y <= 0) p = [signNZ(x) * (1 - Math.abs(z)), signNZ(z) * (1 - Math.abs(x))];
    f = [0.5 * p[0] + 0.5, 0.5 * p[1] + 0.5];
  } else {
    [x, y, z] = normalise([x, Math.max(y, HEMI_MIN_Y), z]);
    const s = Math.abs(x) + Math.abs(y) + Math.abs(z);
    [x, y, z] = [x / s, y / s, z / s];
    f = [0.5 * (x + z) + 0.5, 0.5 * (x - z) + 0.5];
  }
  const clamp01 = (v) => Math.min(1, Math.max(0, v));
  return [clamp01(f[0]) * (cloud.cols - 1), clamp01(f[1]) * (cloud.rows - 1)];
}

function nearestListed(cloud, direction) {
  const d = normalise(direction);
  let best = -Infinity;
  let k = 0;
  for (let i = 0; i < cloud.cols * cloud.rows; i++) {
    const t = cloud.directions;
    const dot = d[0] * t[4 * i] + d[1] * t[4 * i + 1] + d[2] * t[4 * i + 2];
    if (dot > best) [best, k] = [dot, i];
  }
  const node = [k % cloud.cols, Math.floor(k / cloud.cols)];
  return { frames: [node, node, node], weights: [1, 0, 0] };
}

// direction: unit, from the cloud towards the viewer. frames: [col, row] of each.
export function blendFrames(cloud, direction) {
  if (cloud.layout === "explicit") return nearestListed(cloud, direction);
  const g = toGrid(cloud, direction);
  const base = [
    Math.min(Math.max(Math.floor(g[0]), 0), cloud.cols - 2),
    Math.min(Math.max(Math.floor(g[1]), 0), cloud.rows - 2),
  ];
  const [u, v] = [g[0] - base[0], g[1] - base[1]];
  const second = u > v ? [base[0] + 1, base[1]] : [base[0], base[1] + 1];
  return {
    frames: [base, second, [base[0] + 1, base[1] + 1]],
    weights: [Math.min(1 - u, 1 - v), Math.abs(u - v), Math.min(u, v)],
  };
}
