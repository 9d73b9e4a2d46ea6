"""Everything that judges cloudbake's methods, in one package, named by what it computes.

Numpy oracles of cloudbake's own model (they share only its definitions: phase, opacity, the
light-buffer geometry; slow, for small clouds):

- `light_pass`: light_pass_oracle, the light pass's sequential recurrence in float64;
- `eye_pass`: eye_pass_oracle, the eye pass composited per pixel centre.

Independent references (they share no code with the methods):

- `kernel`: the Harris splat as a per-particle opacity profile;
- `density`: the kernels voxelised into an extinction grid (numpy only);
- `transmittance`: the numpy alpha oracle and a ray marcher over the grid (numpy only);
- `pathtrace`: path_traced_image, a Mitsuba 3 volumetric render of the grid (optional extra);
- `cache`: the path-traced images cached by a hash of their inputs.
"""
