// A bake manifest (atlas.json) → one record per cloud: everything the impostor shader needs.
// Reads only the manifest's own fields (README, "the manifest"); nothing is guessed.

export const LAYOUT_KINDS = { "hemi-octahedral": 0, "octahedral": 1, "latlong": 2, "explicit": 3 };

function cloudSections(manifest) {
  const section = manifest.cloudbake;
  return section.clouds ?? [section];
}

// Per frame (col, row): the content rect (x, y, w, h) in texels, y from the top, direction
// and up (the frame's basis, for six-way relighting).
function frameTable(manifest, section) {
  const { cols, rows } = section.layout;
  const rects = new Float32Array(cols * rows * 4);
  const directions = new Float32Array(cols * rows * 4);
  const ups = new Float32Array(cols * rows * 4);
  for (const record of section.frames) {
    const r = manifest.frames[record.name].frame;
    const k = 4 * (record.row * cols + record.col);
    rects.set([r.x, r.y, r.w, r.h], k);
    directions.set([...record.direction, 0], k);
    ups.set([...record.up, 0], k);
  }
  return { rects, directions, ups };
}

// The six-way maps' declaration (cloudbake.maps["six-way"]) for the map file the page reads,
// the bake's ambient and the cloud's exposure (the factor of its 8-bit outputs, which the
// canvas is); null without maps.
function sixwayRecord(manifest, section, mapUrl) {
  const declared = section.maps?.["six-way"];
  if (!mapUrl || !declared) return null;
  const image = imageEntry(manifest, declared.images, mapUrl);
  return {
    straight: image.alpha === "straight",
    valueScale: declared.value_scale,
    ambient: manifest.cloudbake.model.ambient,
    exposure: section.exposure?.factor ?? 1,
  };
}

// The entry of the image file at url: in `images`, or a texture file (--texture), which is
// described as images are by cloudbake.textures (its alpha is the section's).
function imageEntry(manifest, images, url) {
  const name = url.split("/").pop();
  const textures = manifest.cloudbake.textures;
  const texture = textures?.files?.[name];
  return images[name] ?? { ...texture, alpha: textures?.alpha, texture: Boolean(texture) };
}

function imageEncoding(manifest, imageUrl) {
  const image = imageEntry(manifest, manifest.cloudbake.images, imageUrl);
  // atlas.exr: linear and premultiplied, so both flags are off; an sRGB texture is sampled
  // through its sRGB block format, which the GPU decodes (textures.js), so it is off too.
  return { srgb: image.color_space === "sRGB" && !image.texture,
    straight: image.alpha === "straight" };
}

// mapUrl: the positive six-way map the page reads, or null.
export function cloudRecords(manifest, imageUrl, mapUrl = null) {
  const size = manifest.meta.size;
  return cloudSections(manifest).map((section) => ({
    name: section.cloud.name,
    centre: section.bounds.centre,
    radius: section.bounds.radius,
    layout: section.layout.name,
    kind: LAYOUT_KINDS[section.layout.name],
    swapXZ: section.layout.convention === "godot",
    cols: section.layout.cols,
    rows: section.layout.rows,
    content: section.tile.content,
    atlasSize: [size.w, size.h],
    ...frameTable(manifest, section),
    ...imageEncoding(manifest, imageUrl),
    sixway: sixwayRecord(manifest, section, mapUrl),
  }));
}
