"""Outputs appear whole or not at all, and never at the cost of a user's files.

Each output is written into a hidden staging sibling and renamed into place. The staging name
carries its owner (pid, process start time, boot id), so the next run into the same place can
tell a killed run's leftovers from a live run's work and removes only the former. `--overwrite`
replaces only a folder cloudbake wrote (its report.json or marker says so), as a whole; the
input itself, or a folder holding it, is never an output.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterable, Iterator
from pathlib import Path

from cloudbake.errors import CloudbakeError
from cloudbake.interrupt import held

#: A file a writer of cloudbake folders without a report.json leaves to mark them as its own.
MARKER = ".cloudbake"
_TAG = "cloudbake-"  #: staging names: .<target>.cloudbake-<pid>-<start>-<boot>-<random><end>
_PARTIAL, _OLD = ".partial", ".old"


def write_json(path: Path, document: object) -> None:
    """Stable JSON: sorted keys, two-space indent, UTF-8, trailing newline."""
    text = json.dumps(document, indent=2, sort_keys=True, ensure_ascii=False, allow_nan=False)
    path.write_text(text + "\n", encoding="utf-8")


def mark_as_ours(folder: Path) -> None:
    """Leave MARKER in a folder cloudbake writes without a report.json (a skybox), so that
    `--overwrite` may later replace it."""
    (folder / MARKER).write_text("written by cloudbake\n", encoding="utf-8")


def is_cloudbake_output(folder: Path) -> bool:
    """A folder a cloudbake bake wrote: it holds our marker, or a report.json of ours."""
    if (folder / MARKER).is_file():
        return True
    try:
        report = json.loads((folder / "report.json").read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return False
    return isinstance(report, dict) and isinstance(report.get("cloudbake"), dict)


# --- who owns a staging entry --------------------------------------------------------------

def _boot_id() -> str:
    try:
        return Path("/proc/sys/kernel/random/boot_id").read_text().strip().replace("-", "")[:12]
    except OSError:
        return "0"


def _start_time(pid: int) -> str | None:
    """The process's start time in clock ticks since boot ("0" where /proc is missing);
    None when there is no such process, or only its zombie (killed, never reaped: in a
    container whose PID 1 does not reap orphans, a killed worker stays one)."""
    if not Path("/proc/self/stat").exists():
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return None
        except PermissionError:
            pass
        return "0"
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = stat.rsplit(")", 1)[1].split()  # the name in (...) may hold spaces
    if fields[0] in ("Z", "X"):  # field 3, the state: zombie or dead
        return None
    return fields[19]  # field 22


def _owner_token() -> str:
    return f"{os.getpid()}-{_start_time(os.getpid()) or '0'}-{_boot_id()}"


def _owner_alive(token: str) -> bool:
    pid, start, boot = token.split("-")
    if boot != _boot_id():
        return False
    return _start_time(int(pid)) == start


def _staging_owner(entry: Path, target: Path) -> str | None:
    """The owner token of a staging entry of `target`, or None if it is not one."""
    prefix = f".{target.name}.{_TAG}"
    if not entry.name.startswith(prefix):
        return None
    parts = entry.name[len(prefix):].split("-")
    if len(parts) < 4 or not (parts[0].isdigit() and parts[1].isdigit()):
        return None
    return "-".join(parts[:3])


def remove_stale_staging(target: Path) -> list[Path]:
    """Remove the staging folders and files of runs into `target` whose process is gone.

    A live run's staging is left alone. A killed run's `.old` copy (the previous output, moved
    aside while the new one was renamed in) is put back when `target` is missing, not deleted.
    Returns what was removed (or restored).
    """
    target = Path(os.path.abspath(target))
    parent = target.parent
    removed: list[Path] = []
    try:
        entries = sorted(parent.iterdir())
    except OSError:
        return removed
    for entry in entries:
        token = _staging_owner(entry, target)
        if token is None or _owner_alive(token):
            continue
        if entry.name.endswith(_OLD) and not target.exists() and not target.is_symlink():
            os.replace(entry, target)
        elif entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry, ignore_errors=True)
        else:
            entry.unlink(missing_ok=True)
        removed.append(entry)
    return removed


def _staging_name(target: Path, end: str) -> tuple[str, str]:
    """mkdtemp/mkstemp prefix and suffix of a staging entry owned by this process."""
    return f".{target.name}.{_TAG}{_owner_token()}-", end


# --- what may be written where -------------------------------------------------------------

def _resolved(path: str | Path) -> Path:
    return Path(os.path.realpath(path))


def _check_not_an_input(target: Path, inputs: Iterable[str | Path], is_folder: bool) -> None:
    where = _resolved(target)
    for source in inputs:
        source_path = _resolved(source)
        if source_path == where:
            raise CloudbakeError("the output is the input; write to another path "
                                 "(cloudbake never replaces its input)", file=str(target))
        if is_folder and where in source_path.parents:
            raise CloudbakeError(
                f"the output folder holds the input ({source}); replacing it would delete the "
                "input: write to a new or empty folder", file=str(target))


def _check_folder_target(target: Path, overwrite: bool,
                         owned: Callable[[Path], bool]) -> None:
    if not os.path.abspath(target).rstrip(os.sep):
        raise CloudbakeError("cannot write to the root folder; name a new folder",
                             file=str(target))
    if not target.exists():
        return
    if not target.is_dir():
        raise CloudbakeError("the output exists and is not a folder; name a folder",
                             file=str(target))
    here = _resolved(os.getcwd())
    if _resolved(target) in (here, *here.parents):  # it is replaced by a rename: cwd would go
        raise CloudbakeError("the output is the folder you are in (or holds it); name a "
                             "folder inside it, e.g. -o out", file=str(target))
    contents = sorted(p.name for p in target.iterdir())
    if not contents:
        return
    if not owned(target):
        shown = ", ".join(contents[:3]) + (", …" if len(contents) > 3 else "")
        raise CloudbakeError(
            f"the output folder holds files cloudbake did not write ({shown}); --overwrite "
            "replaces only a previous bake: name a new or empty folder", file=str(target))
    if not overwrite:
        raise CloudbakeError("output already exists (a previous bake); pass --overwrite to "
                             "replace it", file=str(target))


def _check_file_target(target: Path, overwrite: bool) -> None:
    if target.is_dir():
        raise CloudbakeError("the output is a folder; name a file", file=str(target))
    if target.exists() and not overwrite:
        raise CloudbakeError("output already exists; pass --overwrite to replace it",
                             file=str(target))


def check_output_file(out: str | Path, *, overwrite: bool = False,
                      inputs: Iterable[str | Path] = ()) -> None:
    """What staged_file would refuse, checked before the work that precedes the write."""
    target = Path(os.path.abspath(out))
    _check_not_an_input(target, inputs, is_folder=False)
    _check_file_target(target, overwrite)


def check_writable_folder(folder: str | Path, error: type[CloudbakeError] = CloudbakeError
                          ) -> None:
    """Raise `error` unless `folder` exists as a writable folder or could be made."""
    path = Path(os.path.abspath(folder))
    existing = next(p for p in (path, *path.parents) if p.exists())
    if not existing.is_dir():
        raise error(f"cannot make this folder: {existing} is a file", file=str(folder))
    if not os.access(existing, os.W_OK | os.X_OK):
        raise error(f"cannot make or write this folder: {existing} is not writable",
                    file=str(folder))


def relative_path(path: str | Path, start: str | Path) -> str:
    """`path` relative to the folder `start` with forward slashes (a USD asset path)."""
    return Path(os.path.relpath(os.path.abspath(path), os.path.abspath(start))).as_posix()


@contextlib.contextmanager
def _parent_folder(target: Path) -> Iterator[Path]:
    """The folder the staging copy goes in.

    Missing parent folders are made (as `mkdir -p` would) and, if the write then fails,
    removed again: a failed bake leaves nothing behind, not even an empty folder.
    """
    parent = target.parent
    missing = [p for p in (parent, *parent.parents) if not p.exists()]  # innermost first
    try:
        with held():  # a signal now is raised inside the `try`, which removes what was made
            try:
                parent.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise CloudbakeError(f"cannot make the output's parent folder "
                                     f"({exc.strerror})", file=str(target)) from None
        yield parent
    except BaseException:
        for folder in missing:  # only those made here, and only while empty
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


def _cannot_write(target: Path, exc: OSError) -> CloudbakeError:
    return CloudbakeError(f"cannot write the output ({exc.strerror})", file=str(target))


@contextlib.contextmanager
def staged_directory(out: str | Path, *, overwrite: bool = False,
                     inputs: Iterable[str | Path] = (),
                     owned: Callable[[Path], bool] = is_cloudbake_output) -> Iterator[Path]:
    """Yield an empty staging folder that becomes `out` when the block succeeds.

    On any exception (a signal turned into one included) the staging folder is removed and
    `out` is left as it was. `out` may be missing or empty; a folder `owned` recognises (a
    previous bake) is replaced as a whole with overwrite=True, once the new one is complete;
    any other folder, the input or a folder holding one of `inputs` is refused.
    """
    shown = Path(out)
    target = Path(os.path.abspath(out))
    _check_not_an_input(target, inputs, is_folder=True)
    _check_folder_target(target, overwrite, owned)
    with _parent_folder(target) as parent:
        remove_stale_staging(target)
        prefix, suffix = _staging_name(target, _PARTIAL)
        staging: Path | None = None
        try:
            # Held: a signal just after the mkdir is raised inside the `try` that removes it.
            with held():
                try:
                    staging = Path(tempfile.mkdtemp(prefix=prefix, suffix=suffix, dir=parent))
                except OSError as exc:
                    raise _cannot_write(shown, exc) from None
            yield staging
            _replace(staging, target)
        except BaseException:
            if staging is not None:
                shutil.rmtree(staging, ignore_errors=True)
            raise


@contextlib.contextmanager
def staged_file(out: str | Path, *, overwrite: bool = False,
                inputs: Iterable[str | Path] = ()) -> Iterator[Path]:
    """Yield a temporary path beside `out` that is renamed to `out` when the block succeeds.

    The staging path ends in `out`'s suffix (USD picks the format by it). `out` must not be
    one of `inputs`; an existing file is replaced only with overwrite=True.
    """
    shown = Path(out)
    target = Path(os.path.abspath(out))
    _check_not_an_input(target, inputs, is_folder=False)
    _check_file_target(target, overwrite)
    with _parent_folder(target) as parent:
        remove_stale_staging(target)
        prefix, suffix = _staging_name(target, target.suffix)
        staging: Path | None = None
        try:
            with held():  # as in staged_directory
                try:
                    fd, name = tempfile.mkstemp(prefix=prefix, suffix=suffix, dir=parent)
                except OSError as exc:
                    raise _cannot_write(shown, exc) from None
                staging = Path(name)
                os.close(fd)
            os.chmod(staging, 0o666 & ~_umask())  # mkstemp makes it 0600
            yield staging
            os.replace(staging, target)
        except BaseException:
            if staging is not None:
                staging.unlink(missing_ok=True)
            raise


def _umask() -> int:
    umask = os.umask(0)
    os.umask(umask)
    return umask


def _replace(staging: Path, target: Path) -> None:
    os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes it 0700
    if not target.exists():
        os.replace(staging, target)
        return
    with held():  # a signal now would leave neither the old output nor the new one in place
        old = Path(tempfile.mkdtemp(prefix=_staging_name(target, _OLD)[0], suffix=_OLD,
                                    dir=target.parent))
        os.replace(target, old)  # over the empty folder mkdtemp made
        os.replace(staging, target)
        shutil.rmtree(old, ignore_errors=True)  # before a held signal is raised, or it stays
