"""The light pass: one thing with several methods (Harris & Lastra 2001, the light pass).

- `dispatch`: light_pass, which runs the chosen method per directional light;
- `exact`: the sequential recurrence on the device, one round trip (the default);
- `readback`: one draw and one read-back per particle (the paper's own method);
- `slices`: K slices along the light, K round trips (approximate);
- `buffer`, `blocks`, `upload`: the light-buffer geometry, its run and block sums, and the
  particles sorted and uploaded in light order, shared by the methods.
"""
