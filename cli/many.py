"""`cloudbake bake-many`: its own options plus a copy of every `bake` option but INPUT and -o.

Built from the `bake` command's params, so an option added to `bake` applies here too.
"""

from __future__ import annotations

import logging
import os
import sys

import click
from cloudbake.cli.command import CloudbakeCommand, Run
from cloudbake.cli.options import Option, bake_options, overrides

from cloudbake import api

#: `bake` params that bake-many replaces: the input, the output, the output flags (every
#: command's own; --json prints the summary) and --overwrite (an output is re-baked whenever
#: its key differs; --force re-bakes all).
_REPLACED = {"input_path", "out", "as_json", "quiet", "verbose", "overwrite"}


class _CountsBar:
    """A progress bar over assets on stderr (a terminal only), with the counts so far."""

    def __init__(self, enabled: bool):
        self.counts = {"baked": 0, "skipped": 0, "failed": 0}
        self._bar = None
        self._enabled = enabled and sys.stderr.isatty()

    def start(self, total: int) -> None:
        if self._enabled and total:
            self._bar = click.progressbar(length=total, label="bake-many", file=sys.stderr,
                                          item_show_func=lambda _item: self._text())
            self._bar.__enter__()

    def _text(self) -> str:
        return ", ".join(f"{n} {status}" for status, n in self.counts.items())

    def __call__(self, record) -> None:
        self.counts[record.status.value] += 1
        if self._bar is not None:
            self._bar.update(1, current_item=record)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)


def _quiet_dask(verbose: int) -> None:
    """Dask's own log lines (cluster start, nannies, tracebacks as a client closes after the
    scheduler went away) only with -v/-vv: its errors are in the summary already."""
    try:
        import distributed  # importing it sets its loggers' levels: ours are set after
    except ImportError:
        return
    level = logging.INFO if verbose > 1 else logging.WARNING if verbose else logging.CRITICAL
    for name in ["distributed", *logging.root.manager.loggerDict]:  # its config sets children's
        if name == "distributed" or name.startswith("distributed."):  # levels of their own
            logging.getLogger(name).setLevel(level)
    if not verbose:  # also what it logs under other loggers' names (asyncio's, tornado's)
        here = os.path.dirname(distributed.__file__)

        def not_dasks(record: logging.LogRecord) -> bool:
            if record.pathname.startswith(here) or record.name.startswith("distributed"):
                return False
            tb = record.exc_info[2] if record.exc_info else None
            while tb is not None:  # an error raised in Dask's code, logged by another
                if tb.tb_frame.f_code.co_filename.startswith(here):
                    return False
                tb = tb.tb_next
            return True

        handlers = [*logging.getLogger().handlers, *logging.getLogger("distributed").handlers,
                    logging.lastResort]
        for handler in handlers:
            if handler is not None:
                handler.addFilter(not_dasks)


def _memory_limit(_ctx, _param, value: str | None) -> str | None:
    """Dask's own memory limit words: "2GB", "500MiB", "auto", or 0 for none."""
    if value is None or value == "auto":
        return value
    from dask.utils import parse_bytes

    try:
        parse_bytes(value)
    except ValueError:
        raise click.BadParameter(f"{value!r} is not a size (e.g. 2GB, 500MiB, auto, 0)"
                                 ) from None
    return value


def _run(run: Run, inputs, out, jobs, workers, scheduler, retries, force, config_path, timings,
         timeout, memory_limit, reconnect, **kw):
    if not inputs and not jobs:
        raise click.UsageError("give INPUT files or folders, or --jobs JOBS.toml")
    if workers and scheduler:
        raise click.UsageError("--workers sizes the embedded cluster; a --scheduler's cluster "
                               "has its own workers")
    if memory_limit and scheduler:
        raise click.UsageError("--memory-limit is the embedded cluster's; a --scheduler's "
                               "workers have their own (dask worker --memory-limit)")
    bake_options(config_path, kw)  # a contradiction among the options: a usage error
    _quiet_dask(run.verbose)
    bar = _CountsBar(enabled=run.progress)
    try:
        summary = api.bake_many(list(inputs), out, jobs=jobs, config_path=config_path,
                                overrides=overrides(kw), workers=workers, scheduler=scheduler,
                                retries=retries, force=force, record_timings=timings,
                                timeout=timeout, memory_limit=memory_limit, reconnect=reconnect,
                                on_start=bar.start, on_record=bar)
    finally:
        bar.close()
    run.emit(summary, api.format_many_summary)
    if summary["error"]:
        click.echo(f"cloudbake: error: {summary['error']}", err=True)
    sys.exit(1 if summary["totals"]["failed"] else 0)


def command(bake: click.Command) -> click.Command:
    """The bake-many command, its bake options copied from `bake`."""
    own = [
        click.Argument(["inputs"], nargs=-1, metavar="INPUT...",
                       type=click.Path(exists=False)),
        click.Option(["-o", "--output", "out"], required=True, type=click.Path(file_okay=False),
                     help="OUTROOT: each asset bakes into OUTROOT/<name>/; summary.json, logs/."),
        click.Option(["--jobs"], type=click.Path(dir_okay=False), metavar="JOBS.toml",
                     help="Assets with their own option overrides (schemas/jobs.schema.json)."),
        Option(["--workers"], type=click.IntRange(min=1), metavar="N",
               show_default="one per core", help="Worker processes of the embedded cluster."),
        click.Option(["--scheduler"], metavar="tcp://HOST:PORT",
                     help="Bake on an existing Dask cluster instead of an embedded one."),
        click.Option(["--retries"], type=click.IntRange(min=0), default=2, show_default=True,
                     metavar="N",
                     help="Tries after the first for an asset that crashes, or whose worker "
                          "dies, times out or runs out of memory (bad input, full disk: none)."),
        click.Option(["--timeout"], type=click.FloatRange(min=0), default=api.MANY_TIMEOUT_S,
                     show_default=True, metavar="S",
                     help="Seconds one try of an asset may run; then it is stopped (its "
                          "worker restarted) and tried again. 0: no limit."),
        click.Option(["--memory-limit"], metavar="SIZE", callback=_memory_limit,
                     show_default="auto: the machine's memory shared among its cores",
                     help="Dask's memory limit per worker of the embedded cluster (2GB, "
                          "500MiB; 0: none); a bake over it is stopped and tried again."),
        click.Option(["--reconnect"], type=click.FloatRange(min=0),
                     default=api.MANY_RECONNECT_S, show_default=True, metavar="S",
                     help="Seconds to wait for a --scheduler that went away to come back."),
        click.Option(["--force"], is_flag=True, help="Re-bake assets that are up to date."),
    ]
    copied = [p for p in bake.params if p.name not in _REPLACED]
    return CloudbakeCommand(
        "bake-many", callback=_run, params=own + copied,
        help="Bake many USD assets on Dask distributed, one task per asset, each into "
             "OUTROOT/<name>/ exactly as `bake` would; up-to-date outputs are skipped. "
             "INPUT: files, or folders (every .usd/.usda/.usdc/.usdz inside). "
             "Exit 0 when none failed, 1 otherwise; 130/143 on SIGINT/SIGTERM.",
        short_help="Bake many USD assets on Dask distributed.")
