"""The step's one source compiled (``kernel``) against the same source run as plain Python (``GyroHorizon``).

The equations exist once (``instrument/step.py`` and the modules it imports); ``kernel`` compiles
those functions with numba and ``GyroHorizon`` runs them uncompiled. Tolerance 1e-12 rad on every
output: both perform the same IEEE-754 double operations in the same order (no ``fastmath``, so no
reassociation or fused multiply-adds); only the transcendental functions (``atan2``, ``asin``,
``sin``, ``cos``, ``sqrt``) come from a different call path (LLVM's calls into the C math library
instead of CPython's ``math`` module), each within an ulp, about 2e-16 rad at angles of order 1.
1e-12 rad leaves room for such differences to accumulate over a whole flight (8,400 steps).
Discrete outputs (regime, tumbled) must be equal. The physics is checked against an independent
oracle in ``test_oracle.py``.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import SCRIPTS
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import horizon_plugin
from horizon_plugin import log as hlog
from horizon_plugin.instrument import batch, compiled, kernel
from horizon_plugin.instrument.gyro import GyroHorizon, HorizonOutput, HorizonParams
from horizon_plugin.loop.runner import step_instrument
from horizon_plugin.paper import ramp

TOL_RAD = 1e-12
FLOAT_FIELDS = [f for f in HorizonOutput._fields if f not in ("regime", "tumbled", "spin_axis")]

pytestmark = pytest.mark.skipif(not kernel.COMPILED, reason="numba unavailable or HORIZON_PURE_PYTHON set")


def _rows(outs: list[HorizonOutput]) -> np.ndarray:
    return np.array([[*(getattr(o, f) for f in FLOAT_FIELDS), *o.spin_axis] for o in outs])


def max_diff(ref: list[HorizonOutput], comp: list[HorizonOutput]) -> float:
    """Largest difference over every float output and the spin axis; discrete outputs must match.

    A failure prints the first differing step with both values side by side.
    """
    assert len(ref) == len(comp)
    if not ref:
        return 0.0
    a, b = _rows(ref), _rows(comp)
    names = [*FLOAT_FIELDS, "sx", "sy", "sz"]
    d = np.abs(a - b)
    d[np.isnan(a) & np.isnan(b)] = 0.0
    worst = float(np.nanmax(d)) if d.size else 0.0
    if not worst <= TOL_RAD or np.isnan(d).any():
        k, j = np.unravel_index(int(np.nanargmax(d)), d.shape)
        pytest.fail(f"step {k} {names[j]}: reference {a[k, j]!r} compiled {b[k, j]!r} (|diff| {d[k, j]:.3e})")
    for k, (r, c) in enumerate(zip(ref, comp)):
        assert (r.regime, r.tumbled) == (c.regime, c.tumbled), (
            k,
            (r.regime, r.tumbled),
            (c.regime, c.tumbled),
        )
    return worst


def run_both(params: HorizonParams, samples, dt_s: float) -> tuple[list[HorizonOutput], list[HorizonOutput]]:
    """The reference and the compiled instrument on the same samples, as a producer steps them."""
    ref, comp = GyroHorizon(params), compiled.CompiledGyroHorizon(params)
    samples = list(samples)
    return (
        [step_instrument(ref, k, dt_s, s) for k, s in enumerate(samples)],
        [step_instrument(comp, k, dt_s, s) for k, s in enumerate(samples)],
    )


# -- (a) a JSBSim flight's recorded inputs --------------------------------------------------


@pytest.fixture(scope="module")
def case_b_log(tmp_path_factory: pytest.TempPathFactory) -> Path:

    path = tmp_path_factory.mktemp("kernel") / "case_b.mcap"
    horizon_plugin.run_script(SCRIPTS / "turn_entry_25deg_1s_case_b.xml", path)
    return path


@pytest.mark.parametrize(
    "params",
    [
        HorizonParams(),
        HorizonParams(eps_per_s=1 / 6, alpha_rad=math.radians(1.0)),
        HorizonParams(pitch_limit_rad=math.radians(2.0), roll_limit_rad=math.radians(5.0)),  # tumbles
    ],
    ids=["paper", "fast-narrow", "tumbling"],
)
def test_flight_inputs_equal_reference(case_b_log, params):
    # the /fdm inputs of `horizon run scripts/turn_entry_25deg_1s_case_b.xml`, replayed through both
    log = hlog.read_log(case_b_log, topics=("/fdm",))
    ref, comp = run_both(params, hlog.iter_fdm_samples(log), log.dt_s)
    assert len(ref) > 8000
    assert max_diff(ref, comp) <= TOL_RAD
    if params.pitch_limit_rad < 0.1:
        assert any(o.tumbled for o in comp)
    assert {o.regime for o in comp} >= {1}


# -- (c) a ramp ------------------------------------------------------------------------------


@pytest.mark.parametrize("case,left", [("a", False), ("b", True)])
def test_ramp_equals_reference(case, left):
    # the paper's linear-ramp turn entry (c = 0.05 rad/s^2, 25 deg), 60 s with its lead-in
    spec = ramp.RampSpec(0.05, case, 25.0, duration_s=60.0, left=left)
    ref, comp = run_both(HorizonParams(), ramp.samples(spec), spec.dt_s)
    assert max_diff(ref, comp) <= TOL_RAD
    assert {o.regime for o in ref} - {1}  # the ramp saturates a vane port: the switch is exercised


# -- (b) the whole input space ---------------------------------------------------------------

finite = st.floats(allow_nan=False, allow_infinity=False)
angle = st.floats(-7.0, 7.0)  # beyond +-pi: the wraps
force = st.one_of(
    st.floats(-60.0, 60.0),
    st.sampled_from([0.0, 1e-3, -1e-3, 9.80665, -9.80665]),  # free fall, near zero, level, inverted
)
step_strategy = st.tuples(
    st.one_of(st.sampled_from([0.0, 1 / 120, 0.01, 0.1]), st.floats(0.0, 0.5)),  # dt_s
    st.floats(-3.0, 3.0),  # turn rate, rad/s
    force,
    force,
    force,
    angle,  # roll
    st.one_of(st.floats(-1.6, 1.6), st.sampled_from([math.pi / 2, -math.pi / 2]), angle),  # pitch, vertical
)
axis = st.one_of(
    st.sampled_from([(0.0, 0.0, 1.0), (0.0, 0.0, -1.0), (1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.3, 0.2, -0.9)]),
    st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1)).filter(
        lambda v: v[0] ** 2 + v[1] ** 2 + v[2] ** 2 > 1e-6
    ),
)
params_strategy = st.builds(
    HorizonParams,
    eps_per_s=st.one_of(st.just(1 / 12), st.floats(0.0, 5.0)),
    alpha_rad=st.one_of(st.just(math.radians(3.0)), st.floats(1e-4, math.pi)),
    pitch_limit_rad=st.one_of(st.just(math.radians(60.0)), st.floats(1e-3, math.pi / 2)),
    roll_limit_rad=st.one_of(st.just(math.radians(100.0)), st.floats(1e-3, math.pi)),
    min_specific_force_m_s2=st.one_of(st.just(0.5), st.floats(0.0, 20.0)),
)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params=params_strategy, spin_axis=axis, steps=st.lists(step_strategy, min_size=1, max_size=40))
def test_any_inputs_equal_reference(params, spin_axis, steps):
    # free fall, inverted, vertical, tumbling, wraps, large steps: every output, every step
    ref, comp = GyroHorizon(params, spin_axis), compiled.CompiledGyroHorizon(params, spin_axis)
    assert comp.spin_axis == ref.spin_axis
    outs_r = [ref.step(*s) for s in steps]
    outs_c = [comp.step(*s) for s in steps]
    max_diff(outs_r, outs_c)
    assert comp.tumbled == ref.tumbled
    assert comp.spin_axis == pytest.approx(ref.spin_axis, abs=TOL_RAD)


@settings(max_examples=200, deadline=None)
@given(
    good=step_strategy,
    field=st.integers(0, 6),
    bad=st.sampled_from([math.nan, math.inf, -math.inf, -1e-9, -1.0]),
)
def test_bad_input_raises_the_reference_message_and_keeps_the_state(good, field, bad):
    if bad < 0 and not math.isinf(bad) and field != 0:
        bad = math.nan  # a negative value is only bad as a step
    args = list(good)
    args[field] = bad
    ref, comp = GyroHorizon(), compiled.CompiledGyroHorizon()
    ref.step(*good)
    comp.step(*good)
    with pytest.raises(ValueError) as er:
        ref.step(*args)
    with pytest.raises(ValueError) as ec:
        comp.step(*args)
    assert str(ec.value) == str(er.value)
    # the failed step left both states as they were
    max_diff([ref.step(*good)], [comp.step(*good)])


def test_nan_message_names_the_field():
    with pytest.raises(
        ValueError, match=r"instrument input specific_force_y_m_s2 = nan: expected a finite number"
    ):
        compiled.CompiledGyroHorizon().step(0.01, 0.0, 0.0, math.nan, -9.8, 0.0, 0.0)
    with pytest.raises(ValueError, match=r"dt_s = -0.5: expected a step >= 0 s"):
        compiled.CompiledGyroHorizon().step(-0.5, 0.0, 0.0, 0.0, -9.8, 0.0, 0.0)


# -- the drop-in's API ------------------------------------------------------------------------


def test_drop_in_api():
    p = HorizonParams(pitch_limit_rad=math.radians(1.0))
    gh = compiled.CompiledGyroHorizon(p, spin_axis=(0.0, 0.0, 2.0))
    assert gh.params is p and gh.spin_axis == (0.0, 0.0, 1.0) and gh.tumbled is False
    out = gh.step(0.01, 0.0, 0.0, 0.0, -9.8, 0.0, math.radians(5.0))  # nose 5 deg up: past the 1 deg stop
    assert out.tumbled and gh.tumbled and type(out.regime) is int and len(out.spin_axis) == 3
    assert all(isinstance(v, float) for v in out[:8])
    gh.reset((0.1, 0.0, 1.0))
    assert gh.tumbled is False and gh.spin_axis == pytest.approx(
        (0.1 / math.hypot(0.1, 1.0), 0.0, 1 / math.hypot(0.1, 1.0))
    )
    gh.tumbled = True
    assert gh.tumbled
    with pytest.raises(ValueError, match="spin_axis"):
        compiled.CompiledGyroHorizon(spin_axis=(0.0, 0.0, 0.0))
    assert isinstance(compiled.make_instrument(p), compiled.CompiledGyroHorizon)
    # integer arguments are accepted like floats
    assert compiled.CompiledGyroHorizon().step(0, 0, 0, 0, -10, 0, 0).regime == 1


def test_pure_python_switch_and_interpreted_kernel():
    # HORIZON_PURE_PYTHON=1: numba is not imported, make_instrument gives the reference, and the
    # kernel's functions run interpreted with the same results
    code = (
        "import sys, math\n"
        "from horizon_plugin.instrument import compiled, kernel\n"
        "from horizon_plugin.paper import ramp\n"
        "from horizon_plugin.instrument.gyro import GyroHorizon\n"
        "spec = ramp.RampSpec(0.05, 'b', 25.0, duration_s=3.0, lead_in_s=0.5)\n"
        "a, b = GyroHorizon(), compiled.CompiledGyroHorizon()\n"
        "d = 0.0\n"
        "for k, s in enumerate(ramp.samples(spec)):\n"
        "    h = 0.0 if k == 0 else spec.dt_s\n"
        "    args = (h, s.turn_rate_rad_s, *s.specific_force_body_m_s2, s.roll_rad, s.pitch_rad)\n"
        "    ra, rb = a.step(*args), b.step(*args)\n"
        "    d = max(d, max(abs(x - y) for x, y in zip(ra[:8], rb[:8])))\n"
        "print(kernel.COMPILED, type(compiled.make_instrument()).__name__, 'numba' in sys.modules, d)\n"
    )
    env = {**os.environ, kernel.PURE_PYTHON_ENV: "1"}
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert p.returncode == 0, p.stderr
    is_compiled, cls, numba_imported, d = p.stdout.split()
    assert (is_compiled, cls, numba_imported) == ("False", "GyroHorizon", "False")
    assert float(d) <= TOL_RAD


def test_kernel_imports_no_io():
    # like instrument.py: the hot path imports nothing of JSBSim, MCAP, JSON or plotting
    import ast

    tree = ast.parse(Path(kernel.__file__).read_text())
    mods = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            mods |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            mods.add(node.module.split(".")[0])
    assert not mods & {"jsbsim", "mcap", "matplotlib", "orjson", "zstandard"}, mods


# -- the batch replay on the same kernel -----------------------------------------------------


def test_batch_equals_compiled_scalar_and_reference_fallback(case_b_log, monkeypatch):
    log = hlog.read_log(case_b_log, topics=("/fdm",))
    samples = list(hlog.iter_fdm_samples(log))[:2400]
    sets = [
        HorizonParams(),
        HorizonParams(eps_per_s=0.3, alpha_rad=0.01),
        HorizonParams(pitch_limit_rad=0.02),
    ]
    inputs = batch.prepare(samples, log.dt_s, 0.5)
    res = batch.replay_batch(inputs, sets, times_s=[6.0, 1e9], record=True)
    assert (
        res.tilt_rad is not None
        and res.indicated_roll_rad is not None
        and res.indicated_pitch_rad is not None
    )
    for i, p in enumerate(sets):
        comp = compiled.CompiledGyroHorizon(p)
        outs = [step_instrument(comp, k, log.dt_s, s) for k, s in enumerate(samples)]
        tilt = np.array([o.tilt_rad for o in outs])
        assert np.abs(tilt - res.tilt_rad[:, i]).max() <= TOL_RAD
        assert (
            np.abs(np.array([o.indicated_roll_rad for o in outs]) - res.indicated_roll_rad[:, i]).max()
            <= TOL_RAD
        )
        assert (
            np.abs(np.array([o.indicated_pitch_rad for o in outs]) - res.indicated_pitch_rad[:, i]).max()
            <= TOL_RAD
        )
        assert res.max_tilt_rad[i] == pytest.approx(tilt.max(), abs=TOL_RAD)
        assert bool(res.tumbled[i]) == comp.tumbled
    assert np.isnan(res.tilt_at_rad[1]).all()  # a time past the end keeps NaN
    assert res.tumbled[2]
    # without numba the batch runs every set through the reference, with the same results
    monkeypatch.setattr(kernel, "COMPILED", False)
    ref = batch.replay_batch(inputs, sets, times_s=[6.0, 1e9], record=True)
    assert ref.tilt_rad is not None
    assert np.abs(ref.tilt_rad - res.tilt_rad).max() <= TOL_RAD
    np.testing.assert_allclose(ref.tilt_at_rad, res.tilt_at_rad, atol=TOL_RAD, rtol=0)
    np.testing.assert_array_equal(ref.tumbled, res.tumbled)


@pytest.mark.parametrize(
    "params",
    [
        HorizonParams(),
        HorizonParams(compensating_tilt_rad=0.08),
        HorizonParams(position_m=(-0.317, 0.0, -0.676)),
        HorizonParams(inertial_rotation=True, latitude_rad=0.6),
        HorizonParams(rotor_model=True, initial_rotor_speed_frac=0.45, spin_up_time_s=5.0),
    ],
    ids=["paper", "compensated", "located", "inertial", "rotor"],
)
def test_compiled_flight_loop_equals_the_step_loop(params):
    # the replay's compiled loop over a whole flight (replay_rows: CompiledGyroHorizon.run_flight)
    # against the instrument stepped as the co-simulation steps it (the loop's per-step
    # callback): equal value for value (the same kernel on the same inputs), options included
    from horizon_plugin.analysis.replay import output_columns, replay_rows
    from horizon_plugin.instrument.compiled import make_instrument
    from horizon_plugin.instrument.rows import outputs_from_rows
    from horizon_plugin.loop.runner import Collector, drive, instrument_step, sample_blocks
    from horizon_plugin.paper.ramp import RampSpec, samples

    spec = RampSpec(c_rad_s2=0.05, case="b", bank_deg=25.0, duration_s=40.0)
    flight = list(samples(spec))
    col = Collector(keep_all=True)
    drive(sample_blocks(flight, instrument_step(make_instrument(params)), spec.dt_s), [col])
    ref = outputs_from_rows(col.rows)
    cols = output_columns(replay_rows(flight, params, dt_s=spec.dt_s))
    for f in HorizonOutput._fields:
        want = np.array([getattr(o, f) for o in ref])
        assert np.array_equal(cols[f], want), f


# -- one source, and the cache stamped by it --------------------------------------------------


def test_the_reference_runs_the_kernels_own_functions_uncompiled():
    from horizon_plugin.instrument import step

    assert GyroHorizon._step_state is step.step_state
    assert kernel.step_state.py_func.__code__ is step.step_state.__code__
    assert kernel.integrate.py_func.__code__ is step.integrate.__code__
    # the plain functions call plain functions, the compiled ones compiled ones
    assert step.step_state.__globals__["advance"] is step.advance
    assert kernel.step_state.py_func.__globals__["advance"] is not step.advance


def test_the_cache_stamp_follows_every_imported_source(tmp_path):
    # numba keys a cached function on its own file; the package's locator stamps it with the
    # contents of every module of the package its file imports, so a constant changed in the
    # layout recompiles the modules that bake it in (compiled, batch, row_step), and nothing else
    import shutil

    from horizon_plugin.instrument import compiling

    root = tmp_path / "horizon_plugin"
    shutil.copytree(Path(compiling.__file__).parents[1], root, ignore=shutil.ignore_patterns("__pycache__"))
    files = ["instrument/compiled.py", "instrument/batch.py", "loop/row_step.py", "instrument/step.py"]
    before = {f: compiling.source_stamp(root / f, root, cached=False) for f in files}
    assert root / "instrument/layout.py" in compiling.source_files(root / "loop/row_step.py", root)
    layout = root / "instrument/layout.py"
    layout.write_text(layout.read_text().replace("TILT_MARGIN = 1e-12", "TILT_MARGIN = 2e-12"))
    after = {f: compiling.source_stamp(root / f, root, cached=False) for f in files}
    assert all(before[f] != after[f] for f in files)
    erection = root / "instrument/erection.py"
    unrelated = compiling.source_stamp(root / "instrument/mounting.py", root, cached=False)
    erection.write_text(erection.read_text() + "\n")
    assert compiling.source_stamp(root / "instrument/mounting.py", root, cached=False) == unrelated
    assert compiling.source_stamp(root / "instrument/compiled.py", root, cached=False) != after[files[0]]


def test_the_package_locator_is_numbas_first():
    from numba.core import caching

    from horizon_plugin.instrument.compiling import SourceStampedLocator, source_stamp

    assert caching.CacheImpl._locator_classes[0] is SourceStampedLocator
    loc = SourceStampedLocator.from_function(
        kernel.step_state.py_func, kernel.step_state.py_func.__code__.co_filename
    )
    assert loc is not None and loc.get_source_stamp() == source_stamp(step_state_file())
    assert SourceStampedLocator.from_function(np.add, np.__file__) is None  # not the package's


def step_state_file() -> str:
    from horizon_plugin.instrument import step

    return step.__file__
