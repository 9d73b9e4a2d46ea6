"""Six-way lightmaps (`--maps six-way`): each frame under six unit lights along its own axes.

Unity's six-way lighting convention (Unity-Technologies/Graphics,
com.unity.visualeffectgraph/Documentation~/six-way-lighting.md, "Lightmap channel mapping";
the runtime in com.unity.render-pipelines.core/ShaderLibrary/SixWayLighting.hlsl and URP's
SixWayLighting.hlsl, SixWayLightBlend): two RGBA images per frame, positive = (right, top,
back, opacity) and negative = (left, bottom, front, emissive), in the frame's basis x = right,
y = up, z = back (away from the capture camera).

- `axes`: a frame's basis and the six light directions;
- `eye`: the eye pass writing all six values through two render targets;
- `routes`: the exact route (six light passes per frame) and the fast one (light passes over a
  fixed set of directions, interpolated per particle);
- `render`: every frame of a layout into the two atlases.
"""
