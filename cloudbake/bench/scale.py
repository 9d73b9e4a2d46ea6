"""Scale benchmark: time and peak memory as the particle count and the frame count double.

README, "Benchmarks": each bake runs in a Python process of its own that reports its
own peak resident set, so a figure belongs to one bake and not to whatever ran before it.
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cloudbake.errors import CloudbakeError

# The child's own high-water mark: VmHWM of its address space. Not getrusage's ru_maxrss,
# which Linux carries over from the parent across fork and exec (a child of a 1 GiB process
# reports at least 1 GiB).
_CHILD = """
import json, sys
from cloudbake.cli.main import cli
try:
    cli(sys.argv[1:], standalone_mode=False)
finally:
    with open("/proc/self/status") as status:
        hwm = next(line for line in status if line.startswith("VmHWM:"))
    print(json.dumps({"peak_kib": int(hwm.split()[1])}))
"""

#: The smallest bake that runs every stage: a 64² light buffer, 32 px tiles.
SMALL_BAKE = ("--tile", "32", "--light-buffer", "64", "--quiet")


def run_cloudbake(*args: str) -> tuple[float, int]:
    """Run `cloudbake ARGS` in a fresh process: (seconds, peak resident bytes)."""
    started = time.perf_counter()
    done = subprocess.run([sys.executable, "-c", _CHILD, *args], capture_output=True, text=True,
                          timeout=3600, check=False)
    seconds = time.perf_counter() - started
    if done.returncode != 0:
        raise CloudbakeError(f"cloudbake {' '.join(args)} failed: {done.stderr.strip()}")
    peak_kib = json.loads(done.stdout.splitlines()[-1])["peak_kib"]
    return seconds, int(peak_kib) * 1024


def bake_peak(folder: Path, particles: int, frames: int = 2,
              settings: tuple[str, ...] = SMALL_BAKE) -> dict:
    """Generate a cumulus of `particles` and bake it at frames × frames: one row of figures."""
    stage = folder / f"cumulus_{particles}.usdc"
    if not stage.exists():
        run_cloudbake("generate", "cumulus", "-o", str(stage), "--particles", str(particles))
    out = folder / f"out_{particles}_{frames}"
    process, peak = run_cloudbake("bake", str(stage), "-o", str(out), "--frames", str(frames),
                                  "--overwrite", "--timings", *settings)
    report = json.loads((out / "report.json").read_text(encoding="utf-8"))
    return {"particles": report["clouds"][0]["particles"], "frames": f"{frames}x{frames}",
            "seconds": report["timings"]["total"], "process_s": process,
            "peak_mib": peak / 2**20}


def bench_scale(counts: tuple[int, ...] = (25_000, 50_000, 100_000, 200_000),
                frames: tuple[int, ...] = (4, 8, 16), base_count: int = 25_000) -> list[dict]:
    """Rows as the count doubles (2 × 2 frames), then as the frame count doubles (base_count)."""
    with tempfile.TemporaryDirectory(prefix="cloudbake-scale-") as tmp:
        folder = Path(tmp)
        rows = [dict(bake_peak(folder, n, 2), knob="particles") for n in counts]
        rows += [dict(bake_peak(folder, base_count, f), knob="frames") for f in frames]
    return rows


def format_scale_table(rows: list[dict]) -> str:
    lines = ["scale benchmark (each bake in its own process; seconds: the bake's own, without "
             "the process start; 32 px tiles, 64² light buffer)",
             "knob       particles  frames  seconds  peak MiB  × time  × memory"]
    previous: dict[str, dict] = {}
    for row in rows:
        before = previous.get(row["knob"])
        growth = (f"{row['seconds'] / before['seconds']:6.2f}  "
                  f"{row['peak_mib'] / before['peak_mib']:8.2f}") if before else f"{'':6}  {'':8}"
        lines.append(f"{row['knob']:<9}  {row['particles']:>9}  {row['frames']:>6}  "
                     f"{row['seconds']:7.2f}  {row['peak_mib']:8.0f}  {growth}")
        previous[row["knob"]] = row
    return "\n".join(lines)
