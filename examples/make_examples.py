"""Regenerates the bundled example stages (run from the repository root).

    python examples/make_examples.py

- cumulus.usda: one cumulus, one sun; Y-up, metres (what `cloudbake generate` writes).
- two_lights.usda: two cumulus clouds lit by a sun and a warm low evening light, written Z-up
  in centimetres, as many DCC exports are, so a bake exercises the unit and axis conversion.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from cloudbake.generate import EXTRA_LIGHTS, generate, generate_stage
from cloudbake.scene import Light
from cloudbake.usd.write import write_points_stage

HERE = Path(__file__).resolve().parent


def main() -> None:
    generate_stage("cumulus", str(HERE / "cumulus.usda"), seed=1, particles=2000,
                   overwrite=True)
    left, lights = generate("cumulus", 2, 1200)
    right, _ = generate("cumulus", 3, 900)
    clouds = [
        dataclasses.replace(left[0], name="cumulus_west", path="/World/cumulus_west",
                            positions=left[0].positions + [-700.0, 0.0, 0.0]),
        dataclasses.replace(right[0], name="cumulus_east", path="/World/cumulus_east",
                            positions=right[0].positions + [650.0, 120.0, -200.0]),
    ]
    direction, colour = EXTRA_LIGHTS[0]
    evening = Light("evening", "/World/evening", np.asarray(direction) / np.linalg.norm(direction),
                    np.asarray(colour))
    write_points_stage(HERE / "two_lights.usda", clouds, [lights[0], evening], up_axis="Z",
                       meters_per_unit=0.01)


if __name__ == "__main__":
    main()
