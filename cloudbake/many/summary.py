"""OUTROOT/summary.json (schemas/summary.schema.json) and the text bake-many prints."""

from __future__ import annotations

from pathlib import Path

from cloudbake import __version__
from cloudbake.errors import CloudbakeError
from cloudbake.many.records import AssetRecord, Status
from cloudbake.output import staged_file, write_json


def totals(rows: list[dict]) -> dict:
    counts = {status.value: sum(r["status"] == status for r in rows) for status in Status}
    return {"assets": len(rows), **counts}


def summary_document(records: list[AssetRecord], outroot: Path, engine: dict, seconds: float,
                     error: str | None) -> dict:
    rows = [r.document() for r in sorted(records, key=lambda r: r.name)]
    return {"cloudbake": {"version": __version__}, "outroot": str(outroot), "engine": engine,
            "assets": rows, "totals": totals(rows), "seconds": round(seconds, 4),
            "error": error}


def write_summary(outroot: Path, summary: dict) -> Path:
    """summary.json, written whole (staged, renamed into place) over any earlier one; a
    CloudbakeError naming it when it cannot be written (a full disk)."""
    path = outroot / "summary.json"
    try:
        with staged_file(path, overwrite=True) as staging:
            write_json(staging, summary)
    except OSError as exc:
        raise CloudbakeError(f"cannot write the summary ({exc.strerror or exc})",
                             file=str(path)) from None
    return path


def format_summary(summary: dict) -> str:
    """The text `bake-many` prints: the totals, then one line per failed asset."""
    t = summary["totals"]
    lines = [f"{t['assets']} asset(s) into {summary['outroot']}: {t['baked']} baked, "
             f"{t['skipped']} skipped (up to date), {t['failed']} failed "
             f"in {summary['seconds']:.1f} s"]
    lines += [f"  failed {r['name']}: {r['error']} (log: {r['log']})"
              for r in summary["assets"] if r["status"] == "failed"]
    lines.append(f"  summary: {Path(summary['outroot']) / 'summary.json'}")
    return "\n".join(lines)
