// An atlas image → a texture whose row 0 is the image's top row, values as stored:
// atlas.png through createImageBitmap (no premultiplication, no colour conversion), atlas.exr
// (linear, premultiplied half floats) through three.js's EXRLoader.
import * as THREE from "three";
import { fetchOk } from "./fetch.js";

function filtered(texture) {
  texture.flipY = false;  // rects count rows from the image's top
  texture.premultiplyAlpha = false;
  texture.colorSpace = THREE.NoColorSpace;  // decoded in the shader, as the manifest says
  texture.minFilter = THREE.LinearMipmapLinearFilter;
  texture.magFilter = THREE.LinearFilter;
  texture.generateMipmaps = true;
  texture.needsUpdate = true;
  return texture;
}

async function pngTexture(url) {
  const bitmap = await createImageBitmap(await (await fetchOk(url, "image")).blob(), {
    premultiplyAlpha: "none", colorSpaceConversion: "none", imageOrientation: "from-image",
  });
  return filtered(new THREE.Texture(bitmap));
}

async function exrTexture(url) {
  const { EXRLoader } = await import("/three/examples/jsm/loaders/EXRLoader.js");
  const loader = new EXRLoader().setDataType(THREE.HalfFloatType);
  const exr = loader.parse(await (await fetchOk(url, "image")).arrayBuffer());
  // EXRLoader stores the bottom row first; put the top row first, as for the PNG.
  const row = exr.width * 4;
  const data = new exr.data.constructor(exr.data.length);
  for (let y = 0; y < exr.height; y++) {
    data.set(exr.data.subarray((exr.height - 1 - y) * row, (exr.height - y) * row), y * row);
  }
  return filtered(new THREE.DataTexture(data, exr.width, exr.height, THREE.RGBAFormat,
    THREE.HalfFloatType));
}

export function atlasTexture(url) {
  return url.endsWith(".exr") ? exrTexture(url) : pngTexture(url);
}
