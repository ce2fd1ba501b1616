"""The project's outputs as sha256 hashes: every command's files and ``--json`` stdout, made by the
``horizon_plugin`` found first on ``sys.path`` (or under ``--code DIR``).

Two trees that behave the same write the same bytes: the test of a behaviour-preserving change
runs this once for the code before the change (its tree from git) and once for the code after,
on the same machine, and compares the two manifests.

    python tools/output_hashes.py --work DIR [--code DIR] [--no-study]

prints ``{"name": "sha256", ...}``. Files that carry the moment they were made (the owned
folders' manifests, the study's timing) are left out by name, with why, in ``VOLATILE``.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
#: Outputs that record when or how fast they were made, not what: left out of the manifest.
VOLATILE = (".horizon-study.json",)  # the study folder's ownership record: the writer's pid
#: Keys of a ``--json`` object that time the run (wall clock), left out before it is hashed.
TIMINGS = ("wall_s", "steps_per_s")
SCRIPT = "turn_entry_25deg_1s_case_a.xml"
ULOG = "sample_log_small.ulg"

#: (name, arguments): run in order, each in the work folder; later ones read earlier ones' logs.
COMMANDS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("paper", ("paper", "--json", "--out", "paper")),
    ("run", ("run", f"scripts/{SCRIPT}", "--out", "run.mcap", "--duration-s", "20", "--json")),
    (
        "run_native",
        ("run", f"scripts/{SCRIPT}", "--native", "--out", "native.mcap", "--duration-s", "8", "--json"),
    ),
    (
        "run_options",
        (
            "run",
            f"scripts/{SCRIPT}",
            "--out",
            "options.mcap",
            "--duration-s",
            "8",
            "--json",
            "--rotor",
            "--suction-inhg",
            "3.5",
            "--inertial-rotation",
            "--compensating-tilt-deg",
            "4",
            "--position",
            "0.5,0.2,-0.3",
        ),
    ),
    (
        "ramp",
        (
            "ramp",
            "--c",
            "0.04",
            "--case",
            "a",
            "--bank-deg",
            "25",
            "--duration-s",
            "20",
            "--out",
            "ramp.mcap",
            "--json",
        ),
    ),
    (
        "ramp_left_b",
        (
            "ramp",
            "--c",
            "0.05",
            "--case",
            "b",
            "--bank-deg",
            "20",
            "--left",
            "--duration-s",
            "6",
            "--out",
            "ramp_b.mcap",
            "--json",
        ),
    ),
    ("replay", ("replay", "run.mcap", "--out", "replay.mcap", "--alpha-deg", "2", "--json")),
    ("info", ("info", "run.mcap", "--json")),
    ("import", ("import", f"data/{ULOG}", "--out", "import.mcap", "--json")),
    ("export_system", ("export-system", "--out", "system.xml")),
    ("compare", ("compare", "run.mcap", "--out", "compare")),
)
STUDY = ("study", ("study", "--out", "study", "--json"))


def _run(code: Path | None, work: Path, args: tuple[str, ...]) -> bytes:
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONHASHSEED="0")
    if code is not None:
        env["PYTHONPATH"] = str(code)
    p = subprocess.run(
        [sys.executable, "-m", "horizon_plugin", *args], cwd=work, env=env, capture_output=True, check=False
    )
    if p.returncode != 0:
        raise SystemExit(f"horizon {' '.join(args)} failed ({p.returncode}): {p.stderr.decode()[-2000:]}")
    return p.stdout


def _untimed(stdout: bytes) -> bytes:
    """A ``--json`` object without its wall-clock timings (other stdout as it is)."""
    try:
        obj = json.loads(stdout)
    except ValueError:
        return stdout

    def strip(value: object) -> object:
        if isinstance(value, dict):
            return {k: strip(v) for k, v in value.items() if k not in TIMINGS}
        if isinstance(value, list):
            return [strip(v) for v in value]
        return value

    return json.dumps(strip(obj), sort_keys=True).encode()


def manifest(
    work: Path, code: Path | None = None, study: bool = True, replace: tuple[tuple[bytes, bytes], ...] = ()
) -> dict[str, str]:
    """Run every command in ``work`` (made empty) and hash what each wrote and printed.

    ``replace`` holds (old, new) byte strings substituted in every output before it is hashed: the
    differences a change makes on purpose, so that the comparison states them and allows no other.
    """

    def digest(data: bytes) -> str:
        for old, new in replace:
            data = data.replace(old, new)
        return hashlib.sha256(data).hexdigest()

    if work.exists():
        shutil.rmtree(work)
    (work / "scripts").mkdir(parents=True)
    (work / "data").mkdir()
    shutil.copy(REPO / "scripts" / SCRIPT, work / "scripts" / SCRIPT)
    shutil.copy(REPO / "tests" / "data" / "flight_logs" / ULOG, work / "data" / ULOG)
    hashes: dict[str, str] = {}
    for name, args in (*COMMANDS, STUDY) if study else COMMANDS:
        hashes[f"{name}: stdout"] = digest(_untimed(_run(code, work, args)))
    for path in sorted(work.rglob("*")):
        if path.is_file() and path.name not in VOLATILE and path.parent.name != "__pycache__":
            rel = path.relative_to(work).as_posix()
            if rel.startswith(("scripts/", "data/")):
                continue
            hashes[rel] = digest(path.read_bytes())
    return hashes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--work", type=Path, required=True, help="an empty folder to run in (replaced)")
    ap.add_argument("--code", type=Path, help="a tree holding horizon_plugin/ (default: the importable one)")
    ap.add_argument("--no-study", action="store_true", help="leave out horizon study (the longest)")
    args = ap.parse_args()
    print(json.dumps(manifest(args.work.resolve(), args.code, not args.no_study), indent=1, sort_keys=True))


if __name__ == "__main__":
    main()
