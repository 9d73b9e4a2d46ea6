"""References that judge cloudbake's methods and share no code with them (spec/quality.md).

- `kernel`: the Harris splat as a per-particle opacity profile (spec/shading.md);
- `density`: the kernels voxelised into an extinction grid (numpy only);
- `transmittance`: the numpy alpha oracle and a ray marcher over the grid (numpy only);
- `pathtrace`: a Mitsuba 3 volumetric path-traced render of the grid (optional extra).
"""
