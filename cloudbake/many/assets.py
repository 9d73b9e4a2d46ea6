"""Which assets a bake-many run bakes: files, folders of USD files, a jobs file; their names.

Names come from the input file names. Where several inputs share one, each of them gets the
name plus a short digest of its resolved path, so a name never depends on the order of the
command line or on which other files happen to be in the run.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path

from cloudbake.config import read_toml
from cloudbake.errors import CloudbakeError
from cloudbake.schemas import validate

#: What a folder contributes: every file with one of these suffixes inside it, sorted.
USD_SUFFIXES = (".usd", ".usda", ".usdc", ".usdz")

#: Names under OUTROOT that bake-many itself writes, so no asset may take them.
RESERVED = frozenset({"logs", "summary.json"})


@dataclass(frozen=True)
class Asset:
    """One input to bake, the folder name it bakes into, and its own option overrides."""

    name: str
    input: str
    overrides: dict = field(default_factory=dict)  #: {section: {key: value}} (jobs file)


def _folder_inputs(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*")
                  if p.is_file() and p.suffix.lower() in USD_SUFFIXES
                  and not any(part.startswith(".") for part in p.relative_to(folder).parts))


def expand_inputs(inputs: list[str]) -> list[Path]:
    """Files as given, folders replaced by the USD files inside them (sorted)."""
    found: list[Path] = []
    for given in inputs:
        path = Path(given)
        if path.is_dir():
            inside = _folder_inputs(path)
            if not inside:
                raise CloudbakeError(f"no {', '.join(USD_SUFFIXES)} files in this folder",
                                     file=given)
            found += inside
        else:  # a missing file fails as that asset's own error, the rest still bake
            found.append(path)
    return found


def read_jobs(path: str | Path) -> list[tuple[Path, str | None, dict]]:
    """A jobs file's assets as (input, name or None, option overrides), inputs made absolute
    against the jobs file's folder. The file and each asset's options are checked here."""
    source = str(path)
    document = read_toml(path, "jobs file")
    validate(document, "jobs", source=source)
    base = Path(path).parent
    jobs = []
    for number, entry in enumerate(document["asset"], start=1):
        overrides = {k: v for k, v in entry.items() if k not in ("input", "name")}
        validate(overrides, "config", source=f"{source}: asset {number} ({entry['input']})")
        jobs.append((base / entry["input"], entry.get("name"), overrides))
    return jobs


def _path_tag(path: Path) -> str:
    return hashlib.sha256(str(path.resolve()).encode("utf-8")).hexdigest()[:8]


def _drop_repeats(entries: list[tuple[Path, str | None, dict]]
                  ) -> list[tuple[Path, str | None, dict]]:
    """A file also found in a folder given alongside it is baked once; a jobs entry that
    repeats an input with its own name or options is an error."""
    seen: set[Path] = set()
    kept = []
    for path, name, overrides in entries:
        if path.resolve() in seen:
            if name or overrides:
                raise CloudbakeError("this input is listed twice", file=str(path))
            continue
        seen.add(path.resolve())
        kept.append((path, name, overrides))
    return kept


def name_assets(entries: list[tuple[Path, str | None, dict]]) -> list[Asset]:
    """Each entry's output name: its own, else the file's stem, made unique (see the module).

    Names are compared without case (two folders differing only in case are one folder on
    macOS and Windows). A name given in a jobs file must already be unique.
    """
    entries = _drop_repeats(entries)
    given = [name.lower() for _, name, _ in entries if name]
    if len(set(given)) < len(given):
        twice = sorted(n for n in set(given) if given.count(n) > 1)[0]
        raise CloudbakeError(f"two assets are both named {twice!r} in the jobs file")
    if set(given) & RESERVED:
        raise CloudbakeError(f"an asset cannot be named {sorted(set(given) & RESERVED)[0]!r}: "
                             "bake-many writes it")
    taken = set(given) | RESERVED
    stems = [path.stem.lower() for path, name, _ in entries if not name]
    assets = []
    for path, name, overrides in entries:
        if not name:
            shared = stems.count(path.stem.lower()) > 1 or path.stem.lower() in taken
            name = f"{path.stem}-{_path_tag(path)}" if shared else path.stem
        assets.append(Asset(name=name, input=str(path), overrides=overrides))
    return assets


def collect_assets(inputs: list[str], jobs: str | None = None) -> list[Asset]:
    """Every asset of a run: the INPUT files and folders, then the jobs file's assets."""
    entries = [(p, None, {}) for p in expand_inputs(inputs)]
    if jobs:
        entries += read_jobs(jobs)
    if not entries:
        raise CloudbakeError("nothing to bake: give INPUT files or folders, or --jobs")
    return name_assets(entries)
