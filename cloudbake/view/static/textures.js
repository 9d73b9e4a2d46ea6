// The bake's GPU textures (--texture) through three.js's own loaders: KTX2 by KTX2Loader (BC7
// and ASTC uploaded as they are, UASTC transcoded by the Basis transcoder three.js ships, to
// whatever this GPU samples), DDS by DDSLoader. sRGB textures keep their colour space, so
// three.js uploads them in an sRGB block format and the GPU decodes before filtering.
import * as THREE from "three";
import { fetchOk } from "./fetch.js";

// What each format needs of WebGL (null: UASTC transcodes to any GPU).
export const NEEDS = {
  "ktx2-bc7": "EXT_texture_compression_bptc",
  "dds-bc7": "EXT_texture_compression_bptc",
  "ktx2-astc": "WEBGL_compressed_texture_astc",
  "ktx2-uastc": null,
};
const BLOCKS = { "ktx2-bc7": "BC7", "dds-bc7": "BC7", "ktx2-astc": "ASTC 6×6" };
const THREE_BASE = "/three/examples/jsm";
// DDS_HEADER_DXT10.dxgiFormat (after the magic and the 124-byte header), and its BC7 codes.
const DXGI_OFFSET = 128;
const DXGI_BC7 = { 98: THREE.LinearSRGBColorSpace, 99: THREE.SRGBColorSpace };
const DXGI_BC6H_UF16 = 95;

let ktx2 = null;  // one KTX2Loader for the page (each holds a pool of transcoder workers)

async function ktx2Loader(renderer) {
  if (!ktx2) {
    const { KTX2Loader } = await import(`${THREE_BASE}/loaders/KTX2Loader.js`);
    ktx2 = new KTX2Loader().setTranscoderPath(`${THREE_BASE}/libs/basis/`).detectSupport(renderer);
  }
  return ktx2;
}

// Ends the KTX2 transcoder's workers (the page's dispose).
export function disposeLoaders() {
  ktx2?.dispose();
  ktx2 = null;
}

async function ktx2Texture(url, renderer) {
  const loader = await ktx2Loader(renderer);
  const buffer = await (await fetchOk(url, "texture")).arrayBuffer();
  return new Promise((resolve, reject) => loader.parse(buffer, resolve, reject));
}

// three.js 0.187's DDSLoader parses the DX10 header but maps BC6H alone: it is handed the
// header with BC6H's code (the same 16-byte 4×4 blocks, so the same level layout), and the
// texture is then named BC7, in the colour space of the file's own DXGI code.
async function ddsTexture(url) {
  const { DDSLoader } = await import(`${THREE_BASE}/loaders/DDSLoader.js`);
  const buffer = await (await fetchOk(url, "texture")).arrayBuffer();
  const header = new DataView(buffer);
  const dxgi = buffer.byteLength > DXGI_OFFSET + 4 ? header.getUint32(DXGI_OFFSET, true) : -1;
  if (!(dxgi in DXGI_BC7)) throw new Error(`${url}: not a BC7 DDS (DXGI format ${dxgi})`);
  header.setUint32(DXGI_OFFSET, DXGI_BC6H_UF16, true);
  const dds = new DDSLoader().parse(buffer, true);
  if (!dds.mipmaps.length) throw new Error(`${url}: DDSLoader could not read it`);
  const texture = new THREE.CompressedTexture(dds.mipmaps, dds.width, dds.height,
    THREE.RGBA_BPTC_Format);
  texture.colorSpace = DXGI_BC7[dxgi];
  return texture;
}

// The block format `name` needs and this browser lacks, as one line; null where it samples it.
export function unsupported(name, renderer) {
  const extension = NEEDS[name];
  if (!extension || renderer.extensions.has(extension)) return null;
  return `this browser's WebGL cannot sample ${name} (${BLOCKS[name]}): it has no `
    + `${extension}; view it with --texture ktx2-uastc (transcoded) or png`;
}

// The texture `name` (a --texture format) of the file at url, with the first `levels` levels
// of its chain (the manifest's clean_levels: sampling stops there, as textures.sampler says).
export async function compressedTexture(url, name, renderer, levels) {
  const problem = unsupported(name, renderer);
  if (problem) throw new Error(`${url}: ${problem}`);
  const texture = name.startsWith("dds") ? await ddsTexture(url) : await ktx2Texture(url, renderer);
  texture.mipmaps = texture.mipmaps.slice(0, Math.max(1, levels));
  texture.flipY = false;  // rows top-down, as the PNG's
  texture.minFilter = levels > 1 ? THREE.LinearMipmapLinearFilter : THREE.LinearFilter;
  texture.magFilter = THREE.LinearFilter;
  texture.generateMipmaps = false;
  texture.userData.loaded = { name, loader: name.startsWith("dds") ? "DDSLoader" : "KTX2Loader",
    format: texture.format, colorSpace: texture.colorSpace, levels: texture.mipmaps.length };
  texture.needsUpdate = true;
  return texture;
}

// The format an atlas entry is drawn from: `choice` (png, auto or a --texture name) among the
// bake's texture files (entry.textures, listed in auto's order: view/textures.py); auto
// takes the first this browser samples, or the plain image where there is none.
export function pickFormat(entry, choice, renderer) {
  if (choice === "png") return null;
  if (choice !== "auto") return choice;
  return Object.keys(entry.textures).find((n) => !unsupported(n, renderer)) ?? null;
}
