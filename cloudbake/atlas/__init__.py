"""Atlas layout, image files, manifest, and the engine-side reference runtime (no GL)."""
