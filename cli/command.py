"""The one shape of every `cloudbake` command: its output flags, exit codes and clean-up.

Every command is a `CloudbakeCommand`. It adds `--json`, `-q/--quiet` and `-v/--verbose`, sets
the log level, turns SIGINT and SIGTERM into exit 130 and 143 (staged output removed on the
way), turns the errors a user can cause into one line on stderr (and one JSON document with
--json) and an exit code, never a traceback, and hands the callback a `Run`: what to print and
whether a progress bar is wanted. Exit codes (README, "Commands"): 0 success; 1 bad input or
data, or a failed comparison; 2 usage; 3 `compare` could not compare; 130/143 stopped.
"""

from __future__ import annotations

import json
import logging
import sys
from collections.abc import Callable
from dataclasses import dataclass

import click
from cloudbake.cli.options import Option

from cloudbake.errors import CloudbakeError
from cloudbake.interrupt import Interrupted, signals_raise

#: Where the `--json` flag is recorded as soon as click sees it (before any other option is
#: converted), so a usage error raised by a later option can still be answered in JSON.
_JSON_SEEN = "cloudbake.json"


@dataclass(frozen=True)
class Run:
    """What the user asked of the command's output: --json, -q, -v."""

    json: bool = False
    quiet: bool = False
    verbose: int = 0

    @property
    def progress(self) -> bool:
        """A progress bar (on a terminal): not with --json or -q."""
        return not (self.json or self.quiet)

    def emit(self, report: dict, human: Callable[[dict], str]) -> None:
        """The report: as JSON with --json, as `human` words unless -q."""
        if self.json:
            click.echo(json.dumps(report, indent=2, sort_keys=True))
        elif not self.quiet:
            click.echo(human(report))


def _record_json(ctx: click.Context, _param, value: bool) -> bool:
    if value:
        ctx.meta[_JSON_SEEN] = True
    return value


def run_flags() -> list[click.Option]:
    """The output flags every command takes, in the Run's order."""
    return [
        Option(["--json", "as_json"], is_flag=True, is_eager=True, callback=_record_json,
               help="One JSON document on stdout (the report, or the error)."),
        Option(["-q", "--quiet"], is_flag=True, help="Print nothing but errors."),
        Option(["-v", "--verbose"], count=True,
               help="-v: each stage and its time on stderr; -vv: what was chosen and why."),
    ]


_RUN_NAMES = ("as_json", "quiet", "verbose")


def error_document(message: str, exit_code: int, **where) -> str:
    error = {"message": message, **{k: v for k, v in where.items() if v}}
    return json.dumps({"error": error, "exit_code": exit_code}, indent=2, sort_keys=True)


def fail(message: str, exit_code: int, as_json: bool, **where) -> None:
    """One line on stderr (and the JSON document with --json), then exit."""
    click.echo(f"cloudbake: {message}", err=True)
    if as_json:
        click.echo(error_document(message, exit_code, **where))
    sys.exit(exit_code)


def configure_logging(run: Run) -> None:
    """The `cloudbake` logger writes to stderr (with --json too) at the level -q/-v ask."""
    level = (logging.ERROR if run.quiet else logging.DEBUG if run.verbose > 1 else
             logging.INFO if run.verbose else logging.WARNING)
    logger = logging.getLogger("cloudbake")
    logger.handlers.clear()
    handler = logging.StreamHandler(sys.stderr)  # at call time: the runner's stream in tests
    handler.setFormatter(logging.Formatter("cloudbake: %(message)s"))
    logger.addHandler(handler)
    logger.setLevel(level)
    logger.propagate = False


class CloudbakeCommand(click.Command):
    """A click command with cloudbake's output flags, exit codes and signal handling; its
    callback takes the `Run` as its first argument."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.params.extend(run_flags())

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        words = list(args)
        try:
            return super().parse_args(ctx, args)
        except click.UsageError:
            # An error in parsing itself (an unknown option, a missing value) comes before any
            # option is processed: read the words again, leniently, as this command's parser
            # does (so `-o --json` names an output folder, not the flag).
            if self._asks_json(ctx, words):
                ctx.meta[_JSON_SEEN] = True
            raise

    def _asks_json(self, ctx: click.Context, words: list[str]) -> bool:
        parser = self.make_parser(ctx)
        parser.ignore_unknown_options = True
        try:
            values, _, _ = parser.parse_args(words)
        except click.UsageError:
            return False
        return bool(values.get("as_json"))

    def invoke(self, ctx: click.Context):
        run = Run(*(ctx.params.pop(name) for name in _RUN_NAMES))
        configure_logging(run)
        callback = self.callback
        try:
            with signals_raise():
                return ctx.invoke(callback, run, **ctx.params)
        except CloudbakeError as exc:
            fail(f"error: {exc}", exc.exit_code, run.json, file=exc.file, prim=exc.prim)
        except Interrupted as exc:
            fail(f"stopped by {exc}: nothing half-written is left; a previous output is kept",
                 exc.exit_code, run.json)
        except OSError as exc:  # a path the user gave that the system refuses
            where = f"{exc.filename}: " if exc.filename else ""
            fail(f"error: {where}{exc.strerror or exc}", 1, run.json)


class CloudbakeGroup(click.Group):
    """Usage errors as click words them; with --json also as one JSON document on stdout.

    `lazy_commands` (name → a function that builds the command) are imported only when
    named or listed, so `cloudbake bake` never imports fly's renderer, the page or Dask
    (click's documented lazy-loading pattern: list_commands and get_command)."""

    command_class = CloudbakeCommand

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.lazy_commands: dict[str, Callable[[], click.Command]] = {}

    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted({*super().list_commands(ctx), *self.lazy_commands})

    def get_command(self, ctx: click.Context, name: str) -> click.Command | None:
        if name not in self.commands and name in self.lazy_commands:
            self.add_command(self.lazy_commands[name](), name)
        return super().get_command(ctx, name)

    def main(self, args=None, prog_name=None, complete_var=None, standalone_mode=True,
             **extra):
        argv = list(sys.argv[1:] if args is None else args)
        try:
            result = super().main(argv, prog_name, complete_var, standalone_mode=False,
                                  **extra)
        except click.ClickException as exc:
            exc.show()
            if _json_asked(getattr(exc, "ctx", None)):
                click.echo(error_document(exc.format_message(), exc.exit_code))
            sys.exit(exc.exit_code)
        except click.exceptions.Abort:
            click.echo("cloudbake: stopped", err=True)
            sys.exit(130)
        if not standalone_mode:
            return result
        sys.exit(result if isinstance(result, int) else 0)


def _json_asked(ctx: click.Context | None) -> bool:
    return bool(ctx is not None and ctx.meta.get(_JSON_SEEN))
