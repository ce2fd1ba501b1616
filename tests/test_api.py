"""The public Python API: cheap to import, the examples' numbers against independent computations,
the attached horizon's frames, publishing and log, and its one-line refusals."""

from __future__ import annotations

import fnmatch
import math
import re
import subprocess
import sys
import tomllib

import jsbsim
import numpy as np
import pytest
from helpers import REPO

import horizon_plugin
from horizon_plugin import GyroHorizon, HorizonParams, attach, read_log, regime_name
from horizon_plugin.core import properties as P
from horizon_plugin.core.errors import UserInputError
from horizon_plugin.log import iter_fdm_samples
from horizon_plugin.loop.runner import step_instrument

EXAMPLES = REPO / "examples"
#: The compiled instrument (what attach steps) against the Python reference (tests/test_kernel.py).
TOL_RAD = 1e-6


def _example(name: str, *args: str) -> str:
    p = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args], capture_output=True, text=True, timeout=300
    )
    assert p.returncode == 0, p.stderr[-2000:]
    return p.stdout


def _number(text: str, label: str) -> float:
    m = re.search(rf"^{re.escape(label)}:? (-?[0-9.e+-]+)", text, re.M)
    assert m, (label, text[-1000:])
    return float(m.group(1))


def _c1723(*, ic: bool = True) -> jsbsim.FGFDMExec:
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    fdm.load_script("scripts/c1723.xml")
    if ic:
        fdm.run_ic()
    return fdm


def test_import_loads_no_heavy_dependency():
    code = (
        "import sys, horizon_plugin\n"
        "from horizon_plugin import GyroHorizon, HorizonParams, HorizonOutput, regime_name\n"
        "print(sorted(m for m in ('jsbsim', 'numba', 'scipy', 'matplotlib') if m in sys.modules))"
    )
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert p.stdout.strip() == "[]"


def test_public_names_resolve_and_are_documented():
    for name in horizon_plugin.__all__:
        obj = getattr(horizon_plugin, name)
        assert (obj.__doc__ or "").strip(), name
    assert set(horizon_plugin.__all__) <= set(dir(horizon_plugin))
    with pytest.raises(AttributeError, match="no attribute 'cosim'"):
        _ = horizon_plugin.cosim
    # the package docstring names only modules that exist
    import importlib

    for mod in re.findall(r":mod:`(horizon_plugin[\w.]*)`", horizon_plugin.__doc__):
        importlib.import_module(mod)


def test_regime_is_the_logged_number():
    out = GyroHorizon().step(0.0, 0.0, 0.0, 0.0, -9.8, 0.0, 0.0)
    assert out.regime == 1 and type(out.regime) is int
    assert [regime_name(n) for n in (1, 2, 3, 4)] == ["I", "II", "III", "IV"]
    with pytest.raises(ValueError, match="expected a number 1-4"):
        regime_name(0)


def test_step_the_instrument_example_against_the_paper_model():
    from horizon_plugin.paper import model as paper

    text = _example("step_the_instrument.py")
    e_1s = _number(text, "E at 1 s")
    x, y = paper.solve(paper.linear_ramp_model(0.04, "b"), 1.0)(1.0)
    # the paper's 2-D equations solved by DOP853 with located switches: the instrument's exact
    # geometry departs from them by 1e-10 rad here
    assert e_1s == pytest.approx(math.hypot(x, y), rel=1e-6)
    assert "regime IV" in text  # the lateral port is fully open by 1 s


def test_attach_example_against_its_log(tmp_path):
    log_path = tmp_path / "c1723.mcap"
    text = _example("attach_to_jsbsim.py", str(log_path))
    worst_deg = _number(text, "largest roll error")
    at_s = float(re.search(r"largest roll error: .* deg at t = ([0-9.]+) s", text).group(1))
    log = read_log(log_path)
    assert log.status == "complete" and log.run["source"] == "jsbsim" and log.run["aircraft"] == "c172x"
    fdm, hor = log.topic("/fdm"), log.topic("/horizon")
    assert len(fdm["t_s"]) == 24001  # 200 s at 120 Hz and the initial condition
    # the error recomputed from the logged truth and indication (wrapped to [-pi, pi))
    err = (hor["indicated_roll_rad"] - fdm["roll_rad"] + math.pi) % (2 * math.pi) - math.pi
    k = int(np.argmax(np.abs(err)))
    assert math.degrees(abs(err[k])) == pytest.approx(worst_deg, abs=1e-4)
    assert fdm["t_s"][k] == pytest.approx(at_s, abs=1e-3)
    assert worst_deg > 1.0  # the script banks: the horizon is wrong by degrees, not by nothing
    shown = _number(text, "indicated roll at the end")
    assert shown == pytest.approx(math.degrees(hor["indicated_roll_rad"][-1]), abs=1e-3)


def test_readme_snippet_runs(tmp_path):
    text = (REPO / "README.md").read_text()
    section = text[text.index("## The Python API") : text.index("## Layout")]
    block = re.search(r"\n((?:      .*\n|\n)+)", section[section.index("import jsbsim") - 7 :]).group(1)
    code = "\n".join(line[6:] for line in block.splitlines())
    p = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path
    )
    assert p.returncode == 0, p.stderr[-2000:]
    assert float(p.stdout.strip().splitlines()[-1]) == pytest.approx(
        math.radians(2.80), abs=math.radians(0.01)
    )


def test_attached_steps_pair_frames_publish_and_match_the_reference(tmp_path):
    fdm = _c1723()
    with attach(fdm, log=tmp_path / "a.mcap") as h:
        outs = [h.step()]
        assert h.step() is outs[0]  # a second call in the same frame does not step again
        for _ in range(600):
            fdm.run()
            outs.append(h.step())
            assert fdm[P.OUT_INDICATED_ROLL_RAD] == outs[-1].indicated_roll_rad
            assert fdm[P.OUT_REGIME] == outs[-1].regime
    log = read_log(tmp_path / "a.mcap")
    samples = list(iter_fdm_samples(log))
    assert len(samples) == len(outs) == 601
    # the Python reference stepped on the logged samples, over each sample's own interval
    ref = GyroHorizon(HorizonParams())
    prev_t = 0.0
    for k, (s, o) in enumerate(zip(samples, outs)):
        r = step_instrument(ref, k, s.t_s - prev_t, s)
        prev_t = s.t_s
        assert (
            abs(r.tilt_rad - o.tilt_rad) <= TOL_RAD
            and abs(r.indicated_roll_rad - o.indicated_roll_rad) <= TOL_RAD
        )
        assert r.regime == o.regime == log.topic("/horizon")["regime"][k]


def test_attach_refuses_an_fdm_with_no_aircraft_in_one_line():
    fdm = jsbsim.FGFDMExec(jsbsim.get_default_root_dir())
    fdm.set_debug_level(0)
    with pytest.raises(UserInputError, match="no aircraft loaded") as e:
        attach(fdm)
    assert "\n" not in str(e.value)
    with pytest.raises(UserInputError, match=r"expected a jsbsim\.FGFDMExec"):
        attach("c1723.xml")


def test_step_after_close_and_after_a_reset_are_refused_in_one_line(tmp_path):
    fdm = _c1723()
    h = attach(fdm)
    h.step()
    fdm.run()
    h.step()
    h.close()
    with pytest.raises(UserInputError, match=r"step\(\) after close\(\)") as e:
        h.step()
    assert "\n" not in str(e.value)
    h = attach(fdm)
    for _ in range(3):
        fdm.run()
        h.step()
    fdm.reset_to_initial_conditions(0)
    with pytest.raises(UserInputError, match="time went back"):
        h.step()


def test_the_log_is_incomplete_if_the_flight_raised(tmp_path):
    fdm = _c1723()
    with pytest.raises(RuntimeError, match="pilot error"):
        with attach(fdm, log=tmp_path / "cut.mcap") as h:
            for _ in range(130):
                fdm.run()
                h.step()
            raise RuntimeError("pilot error")
    log = read_log(tmp_path / "cut.mcap")
    assert log.status == "incomplete" and log.metadata["reason"] == "pilot error"
    assert len(log.topic("/fdm")["t_s"]) == 130
    with pytest.raises(RuntimeError):
        with attach(fdm, log=tmp_path / "none.mcap"):
            raise RuntimeError("before any step")
    assert not list(tmp_path.glob("none.mcap*"))  # nothing flown: no log, no partial file


def test_examples_ship_in_the_package():
    globs = tomllib.loads((REPO / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    shipped = [
        g.removeprefix("data/examples/") for g in globs["horizon_plugin"] if g.startswith("data/examples/")
    ]
    assert (REPO / "horizon_plugin" / "data" / "examples").resolve() == EXAMPLES
    for f in EXAMPLES.iterdir():
        assert any(fnmatch.fnmatch(f.name, g) for g in shipped), f.name
    assert {f.name for f in EXAMPLES.glob("*.py")} >= {"step_the_instrument.py", "attach_to_jsbsim.py"}


def test_a_skipped_frame_is_stepped_over_unlogged_and_refused_logged(tmp_path):
    # without a log the next step spans both frames; a log holds one message a frame, so a
    # logged attachment refuses the skip in one line and its log is finished incomplete
    fdm = _c1723()
    dt = fdm.get_delta_t()
    with attach(fdm) as h:
        h.step()
        fdm.run()
        fdm.run()  # a frame skipped: the next step spans both
        h.step()
        assert h.sample.t_s == pytest.approx(2 * dt, abs=1e-12)
        assert h.sample.roll_rad == fdm["attitude/phi-rad"]
    fdm = _c1723()
    log = tmp_path / "skip.mcap"
    with pytest.raises(UserInputError, match=re.escape("call step() after every fdm.run() when logging")):
        with attach(fdm, log=log) as h:
            h.step()
            fdm.run()
            fdm.run()
            h.step()
    assert read_log(log).status == "incomplete"
