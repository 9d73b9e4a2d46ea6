"""Outputs appear whole or not at all: write into a hidden sibling, then rename into place."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path

from cloudbake.errors import CloudbakeError


def write_json(path: Path, document: object) -> None:
    """Stable JSON: sorted keys, two-space indent, UTF-8, trailing newline."""
    text = json.dumps(document, indent=2, sort_keys=True, ensure_ascii=False, allow_nan=False)
    path.write_text(text + "\n", encoding="utf-8")


@contextlib.contextmanager
def _parent_folder(target: Path, exists_is_ok: bool) -> Iterator[Path]:
    """The folder the staging copy goes in; refuses an existing output unless allowed.

    Missing parent folders are made (as `mkdir -p` would) and, if the write then fails,
    removed again: a failed bake leaves nothing behind, not even an empty folder.
    """
    if target.exists() and not exists_is_ok:
        raise CloudbakeError("output already exists; pass --overwrite to replace it",
                             file=str(target))
    parent = target.parent if str(target.parent) else Path(".")
    missing = [p for p in (parent, *parent.parents) if not p.exists()]  # innermost first
    try:
        parent.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise CloudbakeError(f"cannot make the output's parent folder ({exc.strerror})",
                             file=str(target)) from None
    try:
        yield parent
    except BaseException:
        for folder in missing:  # only those made here, and only while empty
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise


def _cannot_write(target: Path, exc: OSError) -> CloudbakeError:
    return CloudbakeError(f"cannot write the output ({exc.strerror})", file=str(target))


@contextlib.contextmanager
def staged_directory(out: str | Path, *, overwrite: bool = False) -> Iterator[Path]:
    """Yield an empty staging folder that becomes `out` when the block succeeds.

    On any exception the staging folder is removed and `out` is left as it was. An existing
    `out` is replaced only with overwrite=True (and only once the new one is complete).
    """
    target = Path(out)
    empty_dir = target.is_dir() and not any(target.iterdir())
    with _parent_folder(target, overwrite or empty_dir) as parent:
        try:
            staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial",
                                            dir=parent))
        except OSError as exc:
            raise _cannot_write(target, exc) from None
        try:
            yield staging
            _replace(staging, target)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise


@contextlib.contextmanager
def staged_file(out: str | Path, *, overwrite: bool = False) -> Iterator[Path]:
    """Yield a temporary path beside `out` that is renamed to `out` when the block succeeds."""
    target = Path(out)
    with _parent_folder(target, overwrite) as parent:
        try:
            fd, name = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix,
                                        dir=parent)
        except OSError as exc:
            raise _cannot_write(target, exc) from None
        os.close(fd)
        staging = Path(name)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(staging, 0o666 & ~umask)  # mkstemp makes it 0600
        try:
            yield staging
            os.replace(staging, target)
        except BaseException:
            staging.unlink(missing_ok=True)
            raise


def _replace(staging: Path, target: Path) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(staging, 0o777 & ~umask)  # mkdtemp makes it 0700
    if target.exists():
        old = target.with_name(f".{target.name}.old")
        shutil.rmtree(old, ignore_errors=True)
        os.replace(target, old)
        os.replace(staging, target)
        shutil.rmtree(old, ignore_errors=True)
    else:
        os.replace(staging, target)
