// GLSL lives in .glsl files beside the page; fetched once.
import { fetchOk } from "./fetch.js";

const cache = new Map();

export async function shaderSource(name) {
  if (!cache.has(name)) {
    cache.set(name, fetchOk(`/static/${name}`, "shader").then((r) => r.text()));
  }
  return cache.get(name);
}
