// GLSL lives in .glsl files beside the page; fetched once.
const cache = new Map();

export async function shaderSource(name) {
  if (!cache.has(name)) {
    cache.set(name, fetch(`/static/${name}`).then((r) => {
      if (!r.ok) throw new Error(`${name}: HTTP ${r.status}`);
      return r.text();
    }));
  }
  return cache.get(name);
}
