"""bench --flight's table on stdout and its chart of error against time per frame (the
figures come from cloudbake/bench/flight.py `bench_flight`)."""

from __future__ import annotations

from pathlib import Path


def format_flight_table(result: dict) -> str:
    lines = [f"flight: {result['clouds']} clouds × {result['particles_per_cloud']} particles, "
             f"{result['frames']} frames at {result['size'][0]}x{result['size'][1]} on "
             f"{result['renderer']}, {result['spacing_m']:g} m apart, {result['step_m']:g} m per "
             f"frame, {result['descent_deg']:g}° down into the field{_load_note(result)} "
             "(ratios within this run; s/frame: clouds + sky, GL finished, no file output; "
             "in view and particles drawn: means a frame)",
             f"{'mode':18} {'tol°':>7} {'s/frame':>9} {'speedup':>8} {'clouds s':>9} "
             f"{'speedup':>8} {'mean rms':>9} {'max rms':>9} {'updates':>8} {'in view':>8} "
             f"{'particles':>10}"]
    labelled = [(r["mode"], r) for r in result["modes"]]
    labelled += [("sweep", r) for r in result["sweep"]]
    labelled += [(f"speed {r['step_m']:g} m/frame", r) for r in result.get("speeds", [])]
    for label, row in labelled:
        tol = f"{row['tolerance_deg']:g}" if row["tolerance_deg"] != "" else "-"
        lines.append(f"{label:18} {tol:>7} {row['seconds_per_frame']:9.4f} "
                     f"{row['speedup_vs_direct']:8.2f} {row['cloud_seconds_per_frame']:9.4f} "
                     f"{row['cloud_speedup_vs_direct']:8.2f} {row['mean_rms_vs_direct']:9.5f} "
                     f"{row['max_rms_vs_direct']:9.5f} {row['updates']!s:>8} "
                     f"{row['clouds_in_view']:8.1f} {row['particles_per_frame']:10.0f}")
    direct = result["modes"][0]
    sky = direct["seconds_per_frame"] - direct["cloud_seconds_per_frame"]
    lines.append(f"direct draws {result['direct_particles_per_frame']:.0f} particles a frame "
                 f"(visible clouds × particles): {result['direct_us_per_particle']:.2f} µs per "
                 f"particle; the sky pass {sky:.4f} s a frame; the frame floor (layer cleared, "
                 f"no cloud, sky and layer) {result['floor_seconds_per_frame']:.4f} s")
    pool = result["pool"]
    lines.append(f"pool on {pool['clouds']} clouds: {pool['textures_made']} textures made, "
                 f"peak {pool['peak_mib']:.1f} MiB (one screen/2 texture each: "
                 f"{pool['unpooled_mib']:.0f} MiB)")
    lines.append(f"pass-through: pop (frame-to-frame change beyond direct's) dynamic "
                 f"{result['modes'][1]['pop']:.5f}, atlas {result['modes'][2]['pop']:.5f}; "
                 f"max rms on {result['modes'][1]['screen_frames']} screen-impostor frames "
                 f"{result['modes'][1]['screen_max_rms']:.5f}")
    return "\n".join(lines)


def _load_note(result: dict) -> str:
    """", under load (load average L on N cores)" where L ≥ N, else the plain figures."""
    if "load_average" not in result:
        return ""
    load, cores = result["load_average"], result.get("cores") or 1
    figures = f"load average {load:.1f} on {cores} cores"
    return f", under load ({figures})" if load >= cores else f", {figures}"


def write_flight_chart(result: dict, path: Path) -> Path | None:
    """Error against time per frame for each tolerance, direct as a vertical line."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return None
    fig, ax = plt.subplots(figsize=(6.4, 4.0), dpi=100)
    rows = result["sweep"]
    ax.plot([r["seconds_per_frame"] for r in rows], [r["mean_rms_vs_direct"] for r in rows],
            "o-", label="dynamic (mean rms)")
    for r in rows:
        ax.annotate(f"{r['tolerance_deg']:g}°", (r["seconds_per_frame"],
                                                 r["mean_rms_vs_direct"]), fontsize=8)
    atlas = result["modes"][2]
    ax.plot([atlas["seconds_per_frame"]], [atlas["mean_rms_vs_direct"]], "s", color="tab:red",
            label="atlas (mean rms)")
    ax.axvline(result["modes"][0]["seconds_per_frame"], color="grey", ls="--", label="direct")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("seconds per frame")
    ax.set_ylabel("rms vs direct (premultiplied RGBA)")
    load = _load_note(result)
    ax.set_title(f"flight, {result['clouds']} clouds, {result['size'][0]}x{result['size'][1]}"
                 f"{load}", fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": None})
    plt.close(fig)
    return path
