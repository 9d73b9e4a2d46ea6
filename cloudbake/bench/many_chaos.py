"""bake-many under a worker killed every few seconds (issue 26's target): 20 generated
assets on 2 embedded workers, one worker process SIGKILLed every 5 s from the start to the
end of the run (while the cluster starts, idle, mid-bake, mid-write); then every asset baked
alone, as `cloudbake bake` does, and compared byte for byte.
"""

from __future__ import annotations

import itertools
import tempfile
import threading
import time
from pathlib import Path

import psutil

from cloudbake import api

#: The batch: this many generated cumulus assets of PARTICLES each, baked with OPTIONS (a
#: farm asset's size: a bake lasts a good part of the 5 s between kills).
ASSETS, PARTICLES = 20, 20000
OPTIONS = {"frames": 12, "tile": 128}  # about 2 s a bake here: every bake can be hit


def _worker_processes() -> list[psutil.Process]:
    """This process's Dask worker processes (the embedded cluster's, spawned by its nannies)."""
    found = []
    for child in psutil.Process().children(recursive=True):
        try:
            if "spawn_main" in " ".join(child.cmdline()):
                found.append(child)
        except psutil.Error:
            continue
    return found


def _kill_every(period_s: float, first_s: float, stop: threading.Event, killed: list) -> None:
    """SIGKILL one worker process (taking turns) at first_s, then every period_s."""
    turn = itertools.count()
    deadline = time.monotonic() + first_s
    while not stop.wait(max(0.0, deadline - time.monotonic())):
        workers = sorted(_worker_processes(), key=lambda p: p.pid)
        if workers:
            victim = workers[next(turn) % len(workers)]
            try:
                victim.kill()
                killed.append((round(time.monotonic(), 2), victim.pid))
            except psutil.Error:
                pass
        deadline += period_s


def _folder_bytes(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def bench_chaos(assets: int = ASSETS, period_s: float = 5.0, retries: int = 5,
                workers: int = 2) -> dict:
    """The run's figures: wall seconds, kills, statuses, tries, outputs equal to lone bakes."""
    from cloudbake.many import bake_many

    with tempfile.TemporaryDirectory(prefix="cloudbake-chaos-") as tmp:
        root = Path(tmp)
        inputs = []
        for seed in range(1, assets + 1):
            inputs.append(str(root / "in" / f"cloud{seed}.usda"))
            api.generate("cumulus", inputs[-1], seed=seed, particles=PARTICLES)
        stop, killed = threading.Event(), []
        killer = threading.Thread(target=_kill_every, args=(period_s, period_s / 2, stop, killed),
                                  daemon=True)
        started = time.monotonic()
        killer.start()
        try:
            summary = bake_many(inputs, root / "out", overrides={"bake": OPTIONS},
                                workers=workers, retries=retries)
        finally:
            stop.set()
            killer.join()
        wall = time.monotonic() - started
        options = api.options_from(None, {"bake": OPTIONS})
        same = 0
        for path in inputs:
            alone = root / "alone" / Path(path).stem
            api.bake(path, str(alone), options)
            same += _folder_bytes(alone) == _folder_bytes(root / "out" / Path(path).stem)
    attempts = [r["attempts"] for r in summary["assets"]]
    return {"assets": assets, "workers": workers, "period_s": period_s, "wall_s": wall,
            "kills": len(killed), "totals": summary["totals"], "identical": same,
            "attempts": {n: attempts.count(n) for n in sorted(set(attempts))},
            "failed": {r["name"]: r["error"] for r in summary["assets"]
                       if r["status"] == "failed"}}


def format_chaos(row: dict) -> str:
    t = row["totals"]
    return "\n".join([
        f"bake-many chaos: {row['assets']} assets on {row['workers']} workers, a worker "
        f"process SIGKILLed every {row['period_s']:g} s ({row['kills']} kills) in "
        f"{row['wall_s']:.1f} s",
        f"  {t['baked']} baked, {t['failed']} failed; {row['identical']} of {row['assets']} "
        f"byte-identical to a lone `cloudbake bake`",
        "  tries per asset: " + ", ".join(f"{n}: {count} asset(s)"
                                          for n, count in row["attempts"].items()),
        *(f"  failed {name}: {error}" for name, error in row["failed"].items()),
    ])
