"""A run's or a study's length checked against the step bound, before JSBSim starts."""

from __future__ import annotations

from pathlib import Path

from horizon_plugin.core.errors import UserInputError

from .script import parse_script, scenario_scripts, terminates
from .search import check_root, resolve_script

__all__ = ["check_run_size", "check_study_size"]


def check_run_size(
    script: str | Path, duration_s: float | None, max_steps: int | None, root: str | None = None
) -> None:
    """Refuse a script whose run would exceed the step bound, before JSBSim starts.

    Parameters
    ----------
    script
        The script as the user named it.
    duration_s
        ``--duration-s``: the run stops after this much simulated time (``None``: the script's end).
    max_steps
        The bound (default :data:`~horizon_plugin.core.limits.MAX_STEPS`).
    root
        A user's JSBSim root.
    """
    from horizon_plugin.core.limits import check_steps

    path = resolve_script(script, check_root(root))
    sc = parse_script(path)
    if not sc.declared and duration_s is None and terminates(path):
        return  # it may end at its terminate event, long before its end: bounded while it flies
    start = sc.flown_from_s
    end_s = sc.end_s if duration_s is None else min(sc.end_s, start + duration_s)
    check_steps(str(path), end_s - start, sc.dt_s, max_steps)


def check_study_size(scripts: list[Path] | None, max_steps: int | None) -> None:
    """Refuse a study with a scenario longer than the step bound (a script that does not parse is
    the study's reported failure, not refused here).

    Parameters
    ----------
    scripts
        The study's scripts (``None``: the project's scenarios).
    max_steps
        The bound (default :data:`~horizon_plugin.core.limits.MAX_STEPS`).
    """
    from horizon_plugin.core.limits import check_steps

    for script in scripts if scripts is not None else scenario_scripts():
        try:
            sc = parse_script(script)
        except UserInputError:
            continue
        check_steps(str(script), sc.end_s - sc.flown_from_s, sc.dt_s, max_steps)
