"""Fly every stock JSBSim script with JSBSim's own runner and with ``horizon run``, side by side.

JSBSim's data (``jsbsim.get_default_root_dir()``) is copied into a folder as a user's JSBSim root
would be; each script of its ``scripts/`` is flown by JSBSim's own runner (``python -m
jsbsim.script``, at the script's own ``dt``) and by ``horizon run SCRIPT --root ROOT --json``, each
in a subprocess with a time limit. The table (markdown on stdout, JSON with ``--json FILE``) gives each one's
exit status
and wall time, and for ``horizon run`` the flight's kind, the roll-in found, E at 1 s and the
warnings.

    python tools/stock_scripts.py [--only NAME ...] [--timeout-s 900] [--json stock.json]
"""

from __future__ import annotations

import argparse
import json
import math
import os
import platform
import resource
import shutil
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim


def _run(cmd: list[str], timeout_s: float, cwd: Path) -> tuple[int | str, float, float, str, str]:
    """Exit status, wall and CPU seconds (user + system, the child's: less moved by a loaded machine).

    Each run has a folder of its own as its current folder: JSBSim writes a linearization there.
    """
    cwd.mkdir(exist_ok=True)
    t0 = time.perf_counter()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s, cwd=cwd)
    except subprocess.TimeoutExpired:
        return "timeout", time.perf_counter() - t0, math.nan, "", ""
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return p.returncode, time.perf_counter() - t0, cpu, p.stdout, p.stderr


def _cpu_model() -> str:
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return platform.processor() or "unknown"
    names = [line.split(":", 1)[1].strip() for line in text.splitlines() if line.startswith("model name")]
    return names[0] if names else platform.processor() or "unknown"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", help="fly only these scripts (file names)")
    ap.add_argument("--timeout-s", type=float, default=900.0)
    ap.add_argument("--json", metavar="FILE", help="write the rows as JSON here too")
    args = ap.parse_args()
    stock = Path(jsbsim.get_default_root_dir())
    horizon = [sys.executable, "-m", "horizon_plugin"]
    rows = []
    with tempfile.TemporaryDirectory(prefix="stock-root-") as tmp:
        root = Path(tmp) / "root"
        for sub in ("aircraft", "engine", "systems", "scripts"):
            shutil.copytree(stock / sub, root / sub)
        out = Path(tmp) / "out"
        out.mkdir()
        for script in sorted((root / "scripts").glob("*.xml")):
            if args.only and script.name not in args.only:
                continue
            try:
                is_script = ET.parse(script).getroot().tag == "runscript"
            except ET.ParseError:
                is_script = False
            if not is_script:
                continue
            plain_out = out / f"{script.stem}_plain"
            plain_out.mkdir()
            # the wheel's runner flies every script at its own default rate (1/120 s) unless told the
            # script's: given it, both fly the same steps
            run_el = ET.parse(script).getroot().find("run")
            rate = (
                ["--simulation-rate", run_el.get("dt", "")] if run_el is not None and run_el.get("dt") else []
            )
            rc_j, wall_j, cpu_j, _o, _e = _run(
                [
                    sys.executable,
                    "-m",
                    "jsbsim.script",
                    "--root",
                    str(root),
                    "--script",
                    str(script),
                    "--outputpath",
                    str(plain_out),
                    "--nohighlight",
                    *rate,
                ],
                args.timeout_s,
                plain_out,
            )
            log = out / f"{script.stem}.mcap"
            rc_h, wall_h, cpu_h, so, se = _run(
                [*horizon, "run", str(script), "--root", str(root), "--json", "--out", str(log)],
                args.timeout_s,
                out / f"{script.stem}_horizon",
            )
            row: dict[str, object] = {
                "script": script.name,
                "jsbsim_rc": rc_j,
                "jsbsim_wall_s": round(wall_j, 2),
                "jsbsim_cpu_s": round(cpu_j, 2),
                "horizon_rc": rc_h,
                "horizon_wall_s": round(wall_h, 2),
                "horizon_cpu_s": round(cpu_h, 2),
            }
            if rc_h == 0:
                obj = json.loads(so)
                flight = obj.get("flight") or {}
                row.update(
                    kind=flight.get("kind"),
                    roll_in_start_s=obj.get("roll_in_start_s"),
                    E_1s_rad=obj.get("E_1s_rad"),
                    max_tilt_rad=obj.get("max_tilt_rad"),
                    steps=obj.get("steps"),
                    warnings=len(obj.get("warnings", [])),
                )
            else:
                row["error"] = (se.strip().splitlines() or [""])[-1][:200]
            rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    print(f"CPU: {_cpu_model()}; load average at the end {os.getloadavg()[0]:.1f}; times are CPU s (wall s)")
    print()
    print("| script | JSBSim's runner | s | horizon run | s | kind | roll-in (s) | E(1 s) mrad | warnings |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:

        def num(v: object, fmt: str) -> str:
            return format(v, fmt) if isinstance(v, (int, float)) else "-"

        e1 = r.get("E_1s_rad")
        print(
            f"| {r['script']} | {r['jsbsim_rc']} | {r['jsbsim_cpu_s']} ({r['jsbsim_wall_s']}) | "
            f"{r['horizon_rc']} | {r['horizon_cpu_s']} ({r['horizon_wall_s']}) | "
            f"{r.get('kind') or r.get('error', '')} | {num(r.get('roll_in_start_s'), '.3f')} | "
            f"{num(e1 * 1e3 if isinstance(e1, float) else None, '.3f')} | {r.get('warnings', '-')} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
