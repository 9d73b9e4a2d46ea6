"""Print the light-pass benchmark table: exact vs readback (cloudbake/bench/light_pass.py).

    PYTHONPATH=. python benchmarks/light_pass.py --counts 1000,10000,100000
"""

from __future__ import annotations

import click

from cloudbake.bench.light_pass import bench_light_pass, format_table
from cloudbake.shading.model import ModelParams


@click.command()
@click.option("--counts", default="1000,10000,100000", show_default=True,
              help="comma-separated particle counts")
@click.option("--light-buffer", default=ModelParams().light_buffer, show_default=True,
              help="light buffer size L")
@click.option("--seed", default=0, show_default=True)
def main(counts: str, light_buffer: int, seed: int) -> None:
    rows = bench_light_pass(
        tuple(int(c) for c in counts.split(",") if c.strip()),
        ModelParams(light_buffer=light_buffer),
        seed,
    )
    click.echo(format_table(rows))
    click.echo(f"renderer: {rows[0]['renderer']}" if rows else "no counts given")


if __name__ == "__main__":
    main()
