"""Human-readable text for each command's report (the JSON form is the report itself)."""

from __future__ import annotations


def _vec(v) -> str:
    return "(" + ", ".join(f"{x:.4g}" for x in v) + ")"


def _particles(count: int) -> str:
    return f"{count:>8} particle" + ("" if count == 1 else "s")


def format_bake_report(report: dict) -> str:
    lines = [f"baked {len(report['clouds'])} cloud(s) from {report['input']['file']} "
             f"into {report['output']}"]
    for cloud in report["clouds"]:
        lines.append(
            f"  {cloud['name']:<16} {_particles(cloud['particles'])}  "
            f"{cloud['layout']} {cloud['cols']}×{cloud['rows']} frames of {cloud['tile']} px  "
            f"atlas {cloud['atlas']['w']}×{cloud['atlas']['h']}  "
            f"max gap {cloud['angular_coverage_deg']:.2f}°"
            + (f"  ({_limit(report)}: zoom error accepted "
               f"{cloud['zoom_error']:.2f}×)" if cloud["clamped"] else ""))
    packing = report.get("packing")
    if packing:
        lines.append(f"  packed into one {packing['atlas']['w']}×{packing['atlas']['h']} atlas "
                     f"({packing['manifest']}; each cloud's block is a region of it)")
        halved = [f"{c['name']} (tile {c['tile']} px)" for c in report["clouds"] if c["clamped"]]
        if halved:
            lines.append("  halved to fit the pack (the largest clouds keep their tiles): "
                         + ", ".join(halved))
    lines += _vram_lines(report, "  ")
    lines += [f"  note: {n}" for n in report.get("notes", [])]
    lines += [f"  skipped {s['prim']}: {s['reason']}" for s in report.get("skipped", [])]
    return "\n".join(lines)


def _limit(report: dict) -> str:
    """What halves tiles: the atlas limit, and with a budget that too (the reasons say which)."""
    return ("atlas limit or --vram-budget" if "budget_mib" in report.get("vram", {})
            else "atlas limit")


def _vram_lines(report: dict, indent: str) -> list[str]:
    """Video memory, when textures or a budget make it news (a plain bake says nothing)."""
    vram = report.get("vram", {})
    if set(vram.get("bytes", {})) <= {"png", "exr"} and "budget_mib" not in vram:
        return []
    sizes = ", ".join(f"{name} {size / 2**20:.2f} MiB" for name, size in vram["bytes"].items())
    line = f"{indent}video memory (mips included): {sizes}"
    if "budget_mib" in vram:
        line += (f"; budget {vram['budget_mib']:g} MiB of {vram['budget_format']}, largest "
                 f"zoom error {vram['largest_zoom_error']:.2f}×")
    return [line]


def format_shade_report(report: dict) -> str:
    lines = [f"wrote {report['output']}: per-particle colours for "
             f"{len(report['clouds'])} cloud(s), {len(report['lights'])} light(s)"]
    lines += [f"  {c['prim']}: {_particles(c['particles']).strip()}, light-pass round trips "
              f"{c['round_trips']}" for c in report["clouds"]]
    lines += [f"  note: {n}" for n in report.get("notes", [])]
    return "\n".join(lines)


def _expected_lines(entry: dict) -> list[str]:
    """inspect's line on the error to expect at the chosen grid (cloudbake/expected_error.py)."""
    if "clouds" not in entry:
        return [f"    expected error: none quoted ({entry['why']})"]
    ranges = []
    for column, label in (("alpha_plain", "alpha plain"),
                          ("alpha_parallax", "with parallax (--maps depth)"),
                          ("alpha_volumetric", "volumetric (--maps depth,spread)")):
        values = [c[column] for c in entry["clouds"].values()]
        ranges.append(f"{label} {min(values):.2f}–{max(values):.2f}")
    return [f"    expected error at {entry['frames']}×{entry['frames']} (relative RMS, "
            f"reference clouds {', '.join(entry['clouds'])}, tile {entry['measured_tile']}): "
            f"{'; '.join(ranges)}; expected, not measured on this cloud"]


def format_inspect_report(report: dict) -> str:
    stage = report["stage"]
    lines = [f"{report['input']['file']}: up axis {stage['source_up_axis']}, "
             f"{stage['source_meters_per_unit']:g} m per unit, time {stage['time']} "
             "(baked space: Y up, metres)"]
    lines.append(f"lights ({len(stage['lights'])}):")
    for light in stage["lights"]:
        lines.append(f"  {light['name']:<16} {light['path'] or '(default sun)'}  "
                     f"direction {_vec(light['direction'])}  colour {_vec(light['color'])}")
    lines.append(f"clouds ({len(stage['clouds'])}):")
    for cloud, plan in zip(stage["clouds"], report["plans"], strict=True):
        count = _particles(cloud["count"]).strip()
        lines.append(f"  {cloud['name']:<16} {cloud['path']}  {count}  "
                     f"particle radius {cloud['radius']['min']:.4g}–{cloud['radius']['max']:.4g} m"
                     + (f"  primvars: {', '.join(cloud['primvars'])}" if cloud["primvars"] else ""))
        lines.append(f"    bounds: centre {_vec(plan['bounds']['centre'])} "
                     f"radius {plan['bounds']['radius']:.4g} m")
        lines.append(f"    frames: {plan['layout']} {plan['cols']}×{plan['rows']}, largest gap "
                     f"{plan['angular_coverage_deg']:.2f}° to the nearest frame, "
                     f"{plan['blend_coverage_deg']:.2f}° blended (tolerance "
                     f"{plan['angle_tolerance_deg']:.2f}°; {plan['frames_reason']})")
        lines.append(f"    tile: {plan['tile']} px ({plan['content']} px content, gutter "
                     f"{plan['gutter']}); {plan['tile_reason']}")
        lines += _expected_lines(plan["expected_reconstruction"])
        for name, chosen in plan.get("footprints", {}).items():
            probe = chosen["probe_psnr_db"]
            lines.append(f"    {name}: {chosen['block']} ({probe[chosen['block']]:.1f} dB on "
                         f"{chosen['probe_frames']} probe frames, floor "
                         f"{chosen['floor_db']:g} dB; "
                         + ", ".join(f"{b.removeprefix('ASTC_')} {db:.1f}"
                                     for b, db in probe.items()) + ")")
        lines.append(f"    atlas: {plan['atlas']['w']}×{plan['atlas']['h']}"
                     + (f" (clamped to the {_limit(report).replace('atlas ', '')}; zoom "
                        f"error {plan['zoom_error']:.2f}×)"
                        if plan["clamped"] else "")
                     + (f", packed at x {plan['region']['x']}, y {plan['region']['y']}"
                        if "region" in plan else ""))
    lines += _vram_lines(report, "")
    if "packing" in report:
        atlas = report["packing"]["atlas"]
        lines.append(f"packed: one {atlas['w']}×{atlas['h']} atlas for every cloud "
                     f"({report['packing']['method']})")
    for skipped in stage["skipped"]:
        lines.append(f"skipped {skipped['path']}: {skipped['why']}")
    for note in stage.get("notes", []):
        lines.append(f"note: {note}")
    return "\n".join(lines)


def format_generate_report(report: dict) -> str:
    return (f"wrote {report['output']}: {report['kind']} (seed {report['seed']}), "
            f"{_particles(report['particles']).strip()} in {report['clouds']} cloud(s), "
            f"{report['lights']} light(s)")


def format_fly_report(report: dict) -> str:
    means = report["means"]
    line = (f"flew {report['frames']} frames ({report['mode']}, {report['camera']}) into "
            f"{report['output']}: {means['seconds']:.4f} s/frame, "
            f"{report['totals']['updates']} impostor updates")
    if "rms_vs_direct" in report:
        line += f", rms vs direct mean {report['rms_vs_direct']['mean']:.5f}"
    return line


def format_many_summary(summary: dict) -> str:
    from cloudbake.many.summary import format_summary

    return format_summary(summary)
