"""Print the bake-many chaos run: 20 assets, 2 workers, a worker killed every 5 s
(cloudbake/bench/many_chaos.py). Minutes on 2 loaded cores; not part of CI.

    PYTHONPATH=. python benchmarks/many_chaos.py
    PYTHONPATH=. python benchmarks/many_chaos.py --assets 8 --period 3
"""

from __future__ import annotations

import click

from cloudbake.bench.many_chaos import ASSETS, bench_chaos, format_chaos


@click.command()
@click.option("--assets", default=ASSETS, show_default=True, help="generated assets")
@click.option("--period", default=5.0, show_default=True, help="seconds between kills")
@click.option("--retries", default=5, show_default=True, help="bake-many --retries")
def main(assets: int, period: float, retries: int) -> None:
    row = bench_chaos(assets=assets, period_s=period, retries=retries)
    click.echo(format_chaos(row))
    if row["totals"]["baked"] != assets or row["identical"] != assets:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
