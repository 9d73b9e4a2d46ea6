"""Print the light-pass benchmark table: exact vs readback (cloudbake/bench/light_pass.py).

    PYTHONPATH=. python benchmarks/light_pass.py --counts 1000,10000,100000
    PYTHONPATH=. python benchmarks/light_pass.py --profile --counts 10000,100000
    PYTHONPATH=. python benchmarks/light_pass.py --costs

--profile prints where the exact pass's time goes instead (footprints, µs/particle by stage);
--costs what one step of each operation it is built from costs (cloudbake/bench/light_costs.py).
"""

from __future__ import annotations

import click

from cloudbake.bench.light_costs import primitive_costs
from cloudbake.bench.light_pass import (
    bench_light_pass,
    format_profile,
    format_table,
    profile_exact_light_pass,
)
from cloudbake.gl.context import shared_context
from cloudbake.shading.model import ModelParams


@click.command()
@click.option("--counts", default="1000,10000,100000", show_default=True,
              help="comma-separated particle counts")
@click.option("--light-buffer", default=ModelParams().light_buffer, show_default=True,
              help="light buffer size L")
@click.option("--seed", default=0, show_default=True)
@click.option("--profile", is_flag=True, help="profile the exact pass instead (no readback)")
@click.option("--costs", is_flag=True, help="time the shader's primitive operations instead")
@click.option("--repeats", default=3, show_default=True, help="best of this many (--profile)")
def main(counts: str, light_buffer: int, seed: int, profile: bool, costs: bool,
         repeats: int) -> None:
    if costs:
        click.echo("ns per step of 8 invocations (CPU time, best of 3):")
        for op, ns in primitive_costs(shared_context()).items():
            click.echo(f"  {op:<16} {ns:7.1f}")
        return
    chosen = tuple(int(c) for c in counts.split(",") if c.strip())
    params = ModelParams(light_buffer=light_buffer)
    if profile:
        click.echo(format_profile(profile_exact_light_pass(chosen, params, seed, repeats)))
        return
    rows = bench_light_pass(chosen, params, seed)
    click.echo(format_table(rows))
    click.echo(f"renderer: {rows[0]['renderer']}" if rows else "no counts given")


if __name__ == "__main__":
    main()
