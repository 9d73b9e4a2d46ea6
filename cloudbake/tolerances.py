"""Named numerical tolerances, in one place (cf. trimesh's `tol`).

Library code uses the module constants; the tests compare through TOL, whose fields say what
kind of agreement each comparison expects, so that a tolerance is chosen by its reason.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Relative agreement required between the exact light pass and the float64 oracle.
LIGHT_PASS_RTOL = 1e-4
#: A view direction within this angle (degrees) of ±up uses the fallback up axis.
UP_FALLBACK_DEG = 1e-3
#: Margin (fraction of the radius) between the bounding sphere and an orthographic near plane.
CAMERA_MARGIN = 0.05


@dataclass(frozen=True)
class Tolerances:
    """How closely two numbers must agree, by why they may differ at all."""

    #: The same float64 quantity computed two ways (O(1) values): a few thousand ulps of 2⁻⁵².
    float64: float = 1e-12
    #: float64 coordinates up to ~1e5 from the origin (an ulp there is ~1.5e-11) after a chain
    #: of transforms or a voxel grid's offsets: absolute, and relative for O(1) ratios.
    float64_far: float = 1e-9
    #: A float64 value stored as float32 and read back (USD float arrays, glTF): one ulp,
    #: 2⁻²³ ≈ 1.2e-7, relative.
    float32_storage: float = 1.2e-7
    #: float32 arithmetic or a float32 round trip through a few operations (transforms, USD
    #: colours times intensity): a handful of ulps, relative.
    float32: float = 1e-6
    #: Against a constant printed to six significant digits (a value worked out by hand).
    printed: float = 1e-6
    #: The exact light pass (float32 on the device) against the float64 oracle, relative.
    light_pass_rtol: float = LIGHT_PASS_RTOL
    #: GL eye pass vs the numpy eye-pass oracle, absolute on premultiplied RGBA. float32
    #: blending over ≤ 300 layers costs ≲ 300 × 6e-8 relative, and f at a pixel centre differs
    #: by ~1e-6 (interpolated vs exact), moving s by ≲ 1e-6; colours here are ≲ 3, so 1e-4
    #: leaves a 10× margin over the 2e-6 measured (llvmpipe), yet fails any wrong texel, order
    #: or colour term.
    eye_pass_atol: float = 1e-4
    #: ... plus this relative part for bright views (colours ~ 10–100 under forward-peaked
    #: phases, where float32 blending differs by up to 5e-5 relative, measured).
    eye_pass_rtol: float = 2e-4
    #: The page's impostor (float32 on the device, read back from a float target) against
    #: `runtime.reconstruct`, RMS over premultiplied RGBA; measured ≤ 3e-6 on SwiftShader,
    #: while a wrong frame, weight or axis swap costs ≥ 0.1.
    view_rms: float = 1e-3
    #: ... for six-way maps read from their 16-bit PNGs, which the browser decodes to 8 bits
    #: (createImageBitmap): a code step of 1/255 on values ≲ 1 before relighting; measured
    #: ≤ 9.3e-4 on SwiftShader, 3× margin (the EXRs, half float, stay within view_rms).
    view_png16_rms: float = 3e-3
    #: An 8-bit impostor texture (GL_RGBA8, SkyWorks's) against the same impostor in float32,
    #: RMS over the premultiplied RGBA frame: each texel is rounded once to 1/255 (≤ 0.5/255)
    #: and each blend of the capture rounds again; two 8-bit steps, 2/255 ≈ 0.008, bound
    #: both, while a lost or clipped impostor costs the cloud's whole contrast (≳ 0.05).
    impostor_8bit_rms: float = 2.0 / 255.0
    #: The fly's sky against the exact ray it looks along, as a multiple of 1 / face size, on
    #: faces that hold (direction + 1) / 2: within a face the colour changes by ≤ 0.5 per unit
    #: of face coordinate (2 / size a texel), so the half texel clamped at a face's edge is off
    #: by ≤ 0.5 / size and bilinear curvature by far less; 1 / size bounds both, while a
    #: mirrored or misplaced face is off by ~1 (not a multiple of 1 / size: the whole range).
    sky_ray_texels: float = 1.0
    #: ... one splat alone (no blending): only f at a pixel centre, interpolated vs exact
    #: (~1e-6), separates GL from the formula.
    eye_pass_one_splat: float = 1e-5
    #: A particle's colour under a perspective camera (its own phase, evaluated in float32 by
    #: the vertex shader from normalize(eye − c_k)) against numpy's float64 phase, relative,
    #: read as rgb / alpha of one splat: cos θ is a few ulps off, which Henyey–Greenstein
    #: amplifies by 3g / (1 + g² − 2g·cos θ): ≤ 8 in the tests (113 at g = 0.85's very peak,
    #: where a test would need 4e-5), so ≲ 1e-5. Measured ≤ 3.2e-7 (llvmpipe); the per-draw
    #: phase it replaces, or a flipped direction, is ≥ 0.2 off.
    eye_phase_rtol: float = 1e-5
    #: A billboard at an angle to a perspective camera's image plane, its splat kernel per
    #: pixel against float64 ray casting: the corner interpolated in float32 (~1e-6 of the
    #: billboard) through a kernel of slope ≤ 1.5 at an opacity of ~0.4. Measured ≤ 3e-7
    #: (llvmpipe); interpolated without perspective (as orthographic frames are) it is 0.26 off.
    eye_pass_perspective_kernel: float = 1e-5
    #: Unit vectors printed to six decimals (manifests): each component is ≤ 5e-7 off, so a dot
    #: product or a norm of them is ≲ 2e-6 off.
    printed_unit: float = 1e-5
    #: float32 points relative to a float64 centre (USD points, glTF POSITION), metres: ~1e-7 of
    #: the cloud's size, clouds up to ~1 km across.
    points_m: float = 1e-4
    #: Means and ratios of means over float32 images (~1e3 values summed in float32), relative.
    float32_mean: float = 1e-5
    #: A value on 0..1 through a 16-bit PNG code (half a step: 7.6e-6), after a division by an
    #: opacity ≥ 0.5 or a read through float32, absolute.
    png16: float = 1e-4
    #: ... and in code units (0..65535): a 16-bit PNG read back as float32 and scaled by 65535
    #: lands within 65535 · 6e-8 ≈ 4e-3 of an integer.
    png16_code: float = 1e-2
    #: A half-float EXR value (11 significant bits: 2⁻¹¹ ≈ 4.9e-4 relative) against the same
    #: value in 16 bits, absolute on 0..1.
    half_float: float = 1e-3
    #: ... a straight colour from half-float colour / half-float alpha (two such roundings),
    #: relative, with an absolute floor for colours near 0.
    half_float_rtol: float = 2e-3
    half_float_atol: float = 2e-4
    #: Two renders that must differ (finer sampling did change the image): by more than this
    #: somewhere, absolute on premultiplied RGBA.
    visibly_different: float = 1e-3
    #: A float64 direction through a layout's grid and back, or the coverage's Voronoi vertex
    #: found by search, against its exact value, in degrees (and grid units per cell): the
    #: octahedral fold and arccos lose digits.
    angle_deg: float = 1e-6
    #: The hemi-octahedral horizon frames: the layout's y ≥ 0.001 clamp moves them 0.06°, which
    #: changes the smooth synthetic frames by ≲ 1e-3.
    hemi_horizon: float = 2e-3
    #: A profile integrated numerically on its table's grid (trapezoids, the splat's Abel
    #: transform) against the closed form: relative, and absolute where the depth → 0.
    quadrature_rtol: float = 2e-4
    quadrature_atol: float = 1e-7
    #: A formula at a parameter of 1e-6 against its first-order (linear) limit: the next term
    #: is ~1e-6 relative; absolute where both → 0.
    linear_limit_rtol: float = 1e-5
    linear_limit_atol: float = 1e-9
    #: A phase function's mean over the sphere by quadrature against 1: a smooth integrand
    #: (Rayleigh), and a peaked one (Henyey–Greenstein up to g = 0.8).
    sphere_mean_smooth: float = 1e-9
    sphere_mean_peaked: float = 1e-6
    #: A seeded statistical estimate against its expectation: within this many standard
    #: errors (3.5σ: a two-sided chance of 5e-4 were the seed drawn again).
    sigmas: float = 3.5
    #: A path-traced reference re-rendered with a quarter of its samples and another seed:
    #: relative RMS per view (noise grows 2×), the mean colour (relative) and alpha (absolute).
    rerender_rms: float = 0.3
    rerender_mean_rtol: float = 0.1
    rerender_alpha_atol: float = 0.2
    #: A rasterised splat's alpha-weighted centroid against its centre's pinhole projection,
    #: pixels: the disk's coverage of whole pixels moves it by ≲ 1/3 pixel.
    raster_centroid_px: float = 0.35
    #: A disk's radius from its count of covered pixels against the projected radius, relative:
    #: the rim of a disk a few pixels across.
    raster_radius_rtol: float = 0.12


#: The tolerances the tests use.
TOL = Tolerances()
