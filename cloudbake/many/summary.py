"""Per-asset records and OUTROOT/summary.json (schemas/summary.schema.json)."""

from __future__ import annotations

from pathlib import Path

from cloudbake import __version__
from cloudbake.many.assets import Asset
from cloudbake.output import staged_file, write_json

STATUSES = ("baked", "skipped", "failed")


def new_record(asset: Asset) -> dict:
    """An asset's record before anything is known (paths relative to OUTROOT)."""
    return {"name": asset.name, "input": asset.input, "output": asset.name,
            "log": f"logs/{asset.name}.log", "key": None, "status": None, "attempts": 0,
            "seconds": 0.0, "worker": None, "error": None}


def failed(record: dict, error: str, **fields) -> dict:
    """The record as failed with a one-line error."""
    line = " ".join(error.split()) or "failed"
    return dict(record, **fields, status="failed", error=line)


def totals(records: list[dict]) -> dict:
    counts = {status: sum(r["status"] == status for r in records) for status in STATUSES}
    return {"assets": len(records), **counts}


def summary_document(records: list[dict], outroot: Path, engine: dict, seconds: float,
                     error: str | None) -> dict:
    rows = sorted(records, key=lambda r: r["name"])
    rows = [dict(r, seconds=round(float(r["seconds"]), 4)) for r in rows]
    return {"cloudbake": {"version": __version__}, "outroot": str(outroot), "engine": engine,
            "assets": rows, "totals": totals(rows), "seconds": round(seconds, 4),
            "error": error}


def write_summary(outroot: Path, summary: dict) -> Path:
    """summary.json, written whole (staged, renamed into place) over any earlier one."""
    path = outroot / "summary.json"
    with staged_file(path, overwrite=True) as staging:
        write_json(staging, summary)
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
