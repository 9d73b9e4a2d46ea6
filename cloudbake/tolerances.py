"""Named numerical tolerances, in one place (cf. trimesh's `tol`)."""

#: Relative agreement required between the exact light pass and the float64 oracle.
LIGHT_PASS_RTOL = 1e-4
#: A view direction within this angle (degrees) of ±up uses the fallback up axis.
UP_FALLBACK_DEG = 1e-3
#: Margin (fraction of the radius) between the bounding sphere and an orthographic near plane.
CAMERA_MARGIN = 0.05
