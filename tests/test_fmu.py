"""The gyro horizon as an FMI 2.0 co-simulation FMU, checked with fmpy as a master.

A JSBSim flight's log (``horizon run``, 10 s, 1,200 samples) is fed to the FMU through fmpy's
FMI 2.0 API one sample per step: the FMU runs the package's instrument, so it must give the
logged indication to 1e-9 rad (measured: 0, bit for bit). Other communication steps are checked
against the Python instrument stepped the same way (inputs interpolated linearly between the
communication points, the instrument's own step).
"""

from __future__ import annotations

import hashlib
import json
import math
import subprocess
import sys
import time
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from helpers import SCRIPTS, horizon

fmpy = pytest.importorskip("fmpy")
pythonfmu = pytest.importorskip("pythonfmu")

from fmpy import extract, read_model_description  # noqa: E402
from fmpy.fmi1 import FMICallException  # noqa: E402
from fmpy.fmi2 import FMU2Slave  # noqa: E402
from fmpy.validation import validate_fmu  # noqa: E402

from horizon_plugin import log as hlog  # noqa: E402
from horizon_plugin.analysis.replay import replay_rows  # noqa: E402
from horizon_plugin.core.samples import FdmSample  # noqa: E402
from horizon_plugin.export.fmu import export_fmu  # noqa: E402
from horizon_plugin.export.fmu_interface import INPUTS, OUTPUTS, PARAMETERS, UNITS  # noqa: E402
from horizon_plugin.instrument.gyro import GyroHorizon  # noqa: E402
from horizon_plugin.instrument.params import HorizonParams  # noqa: E402
from horizon_plugin.instrument.rows import outputs_from_rows  # noqa: E402
from horizon_plugin.loop.runner import step_instrument  # noqa: E402

#: The Real outputs compared with the log's /horizon fields of the same names.
REAL_OUTPUTS = [v.name for v in OUTPUTS if v.name not in ("regime", "tumbled")]
#: The inputs a log's sample gives (the suction keeps its start value: a log records none).
FED = [v.name for v in INPUTS if v.name != "suction_inhg"]


def _inputs(s: FdmSample) -> list[float]:
    """A log sample as the FMU's inputs, in :data:`FED`'s order (no wind: ground speed = TAS)."""
    f = s.specific_force_body_m_s2
    return [
        s.turn_rate_rad_s,
        s.p_rad_s,
        s.q_rad_s,
        s.r_rad_s,
        f[0],
        f[1],
        f[2],
        s.roll_rad,
        s.pitch_rad,
        s.heading_rad,
        s.tas_m_s,
        s.altitude_m,
    ]


class Master:
    """fmpy driving the FMU through FMI 2.0 calls, as any co-simulation master does."""

    def __init__(self, fmu_path: Path, unzip: Path, parameters: dict[str, float | bool] | None = None):
        self.md = read_model_description(str(fmu_path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        if not unzip.exists():  # extracted once: rewriting a loaded library would crash the process
            extract(str(fmu_path), unzipdir=str(unzip))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=str(unzip),
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="horizon",
        )
        self.fmu.instantiate(loggingOn=True)
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for name, value in (parameters or {}).items():
            if isinstance(value, bool):
                self.fmu.setBoolean([self.vr[name]], [value])
            else:
                self.fmu.setReal([self.vr[name]], [value])
        self.in_vr = [self.vr[n] for n in FED]
        self.out_vr = [self.vr[n] for n in REAL_OUTPUTS]

    def start(self, s: FdmSample) -> list[float]:
        self.fmu.setReal(self.in_vr, _inputs(s))
        self.fmu.exitInitializationMode()
        return self.outputs()

    def step(self, t_s: float, h_s: float, s: FdmSample) -> list[float]:
        self.fmu.setReal(self.in_vr, _inputs(s))
        self.fmu.doStep(currentCommunicationPoint=t_s, communicationStepSize=h_s)
        return self.outputs()

    def outputs(self) -> list[float]:
        reals = list(self.fmu.getReal(self.out_vr))
        return [
            *reals,
            self.fmu.getInteger([self.vr["regime"]])[0],
            self.fmu.getBoolean([self.vr["tumbled"]])[0],
        ]

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()


def cosimulate(
    fmu_path: Path, unzip: Path, samples: list, dt_s: float, every: int = 1, parameters: dict | None = None
) -> np.ndarray:
    """The FMU on every ``every``-th sample, communication step ``every * dt_s``: one row per step."""
    m = Master(fmu_path, unzip, parameters)
    h = every * dt_s
    rows = [m.start(samples[0])]
    for j, k in enumerate(range(every, len(samples), every)):
        rows.append(m.step(j * h, h, samples[k]))
    m.close()
    return np.array(rows, dtype=float)


def python_rows(samples: list, dt_s: float, params: HorizonParams, every: int = 1) -> np.ndarray:
    """The Python instrument (the reference) stepped on the same samples with the same step."""
    inst = GyroHorizon(params)
    rows = []
    for j, s in enumerate(samples[::every]):
        o = step_instrument(inst, j, every * dt_s, s)
        rows.append([*(getattr(o, n) for n in REAL_OUTPUTS), o.regime, o.tumbled])
    return np.array(rows, dtype=float)


def log_rows(log: hlog.LogData) -> np.ndarray:
    """The logged indication in the rows' layout."""
    hor = log.topic(hlog.TOPIC_HORIZON)
    cols = [hor[n] for n in REAL_OUTPUTS]
    cols.append(hor["regime"].astype(float))
    cols.append(hor["tumbled"].astype(float))
    return np.column_stack(cols)


def _max_diff(a: np.ndarray, b: np.ndarray) -> tuple[float, str]:
    d = np.abs(a[:, : len(REAL_OUTPUTS)] - b[:, : len(REAL_OUTPUTS)])
    i, j = np.unravel_index(int(np.argmax(d)), d.shape)
    return float(d[i, j]), f"{REAL_OUTPUTS[j]} at row {i}: {a[i, j]!r} vs {b[i, j]!r}"


@pytest.fixture(scope="module")
def flight(tmp_path_factory):
    """A recorded JSBSim flight: the 25 deg case-b turn entry, 10 s (1,200 samples at 120 Hz)."""
    out = tmp_path_factory.mktemp("flight") / "flight.mcap"
    p = horizon(
        "run", str(SCRIPTS / "turn_entry_25deg_1s_case_b.xml"), "--duration-s", "10", "--out", str(out)
    )
    assert p.returncode == 0, p.stderr
    log = hlog.read_log(out)
    return log, list(hlog.iter_fdm_samples(log))


@pytest.fixture(scope="module")
def fmu_path(tmp_path_factory):
    """The FMU with the paper's instrument (every option off)."""
    return export_fmu(tmp_path_factory.mktemp("fmu") / "gyro_horizon.fmu").path


def test_the_fmu_validates_and_describes_its_variables(fmu_path):
    assert validate_fmu(str(fmu_path)) == []
    md = read_model_description(str(fmu_path))
    assert md.fmiVersion == "2.0" and md.coSimulation is not None and md.modelExchange is None
    assert md.coSimulation.modelIdentifier == "gyro_horizon"
    by = {v.name: v for v in md.modelVariables}
    assert [v.name for v in md.modelVariables if v.causality == "input"] == [v.name for v in INPUTS]
    assert [v.name for v in md.modelVariables if v.causality == "output"] == [v.name for v in OUTPUTS]
    assert [v.name for v in md.modelVariables if v.causality == "parameter"] == [v.name for v in PARAMETERS]
    defined = {u.name for u in md.unitDefinitions}
    assert defined == set(UNITS)
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit in defined, (v.name, v.unit)
    assert by["regime"].type == "Integer" and by["tumbled"].type == "Boolean"
    assert by["inertial_rotation"].type == "Boolean" and by["rotor_model"].type == "Boolean"
    assert {v.variability for v in md.modelVariables if v.causality == "parameter"} == {"fixed"}
    # start values: the paper's instrument, exactly (written to round-trip), level flight as input
    p = HorizonParams()
    assert float(by["eps_per_s"].start) == p.eps_per_s
    assert float(by["alpha_rad"].start) == p.alpha_rad
    assert float(by["roll_limit_rad"].start) == p.roll_limit_rad
    assert by["inertial_rotation"].start in ("false", False)
    assert float(by["specific_force_z_m_s2"].start) == -9.80665
    assert float(by["suction_inhg"].start) == p.suction_inhg
    assert {u.name: u.baseUnit.rad for u in md.unitDefinitions if u.name in ("rad", "rad/s")} == {
        "rad": 1,
        "rad/s": 1,
    }


def test_the_fmu_carries_pythonfmus_prebuilt_library_and_no_copy_of_the_instrument(fmu_path):
    # no compiler: the FMU's library is pythonfmu's shipped linux64 binary, byte for byte
    shipped = (
        Path(pythonfmu.__file__).parent / "resources" / "binaries" / "linux64" / "libpythonfmu-export.so"
    )
    with zipfile.ZipFile(fmu_path) as z:
        names = z.namelist()
        lib = z.read("binaries/linux64/gyro_horizon.so")
        entry = z.read("resources/gyro_horizon_fmu.py").decode()
        params = json.loads(z.read("resources/horizon_params.json"))
    assert hashlib.sha256(lib).digest() == hashlib.sha256(shipped.read_bytes()).digest()
    assert [n for n in names if n.startswith("binaries/")] == ["binaries/linux64/gyro_horizon.so"]
    # the slave is the installed package's: the FMU holds no module of horizon_plugin
    assert not [n for n in names if "horizon_plugin" in n or n.endswith(("instrument.py", "fmu_slave.py"))]
    assert "from horizon_plugin.export.fmu_slave import GyroHorizonSlave" in entry
    assert HorizonParams.from_dict(params["instrument"]) == HorizonParams()


def test_an_fmpy_cosimulation_of_a_logged_flight_gives_the_logged_indication(flight, fmu_path, tmp_path):
    log, samples = flight
    t0 = time.perf_counter()
    rows = cosimulate(fmu_path, tmp_path / "unzip", samples, log.dt_s)
    wall_s = time.perf_counter() - t0
    logged = log_rows(log)
    assert rows.shape == logged.shape == (1200, len(REAL_OUTPUTS) + 2)
    worst, where = _max_diff(rows, logged)
    print(f"FMU vs the logged indication, 1,200 steps: max |diff| {worst:.3g} rad ({where}); {wall_s:.3f} s")
    assert worst <= 1e-9, where
    assert np.array_equal(rows[:, -2:], logged[:, -2:])  # regime and tumbled
    assert set(rows[:, -2]) == {1.0, 4.0}  # the turn entry saturates the lateral port (regime IV)
    assert rows[:, REAL_OUTPUTS.index("tilt_rad")].max() > 0.02  # something happened


@pytest.mark.parametrize("every", [2, 3])
def test_a_communication_step_of_several_log_steps(flight, fmu_path, tmp_path, every):
    # the FMU integrates each communication step with the inputs interpolated linearly between
    # the values of its two ends (the instrument's own step): the Python instrument stepped so
    # gives the same numbers; both stay close to the 120 Hz log
    log, samples = flight
    rows = cosimulate(fmu_path, tmp_path / "unzip", samples, log.dt_s, every=every)
    ref = python_rows(samples, log.dt_s, HorizonParams(), every=every)
    worst, where = _max_diff(rows, ref)
    assert worst <= 1e-12, where
    assert np.array_equal(rows[:, -2:], ref[:, -2:])
    coarse, where = _max_diff(rows, log_rows(log)[::every])
    print(
        f"every {every}: FMU vs Python stepped alike {worst:.3g} rad; "
        f"vs the 120 Hz log {coarse:.3g} rad ({where})"
    )
    assert 0 < coarse < 1e-4


def test_the_instrument_options_through_the_fmu(flight, tmp_path):
    # exported with every option on; the Python instrument with the same parameters on the same
    # inputs (body rates, heading, TAS as ground speed, height) is the reference
    log, samples = flight
    out = tmp_path / "options.fmu"
    p = horizon(
        "export-fmu",
        "--out",
        str(out),
        "--eps-per-s",
        "0.1",
        "--position=1.5,0.2,-0.5",
        "--inertial-rotation",
        "--latitude-deg",
        "35",
        "--rotor",
        "--rotor-start-frac",
        "0.8",
        "--compensating-tilt-deg",
        "2",
    )
    assert p.returncode == 0, p.stderr
    assert validate_fmu(str(out)) == []
    params = HorizonParams(
        eps_per_s=0.1,
        position_m=(1.5, 0.2, -0.5),
        inertial_rotation=True,
        latitude_rad=math.radians(35.0),
        rotor_model=True,
        initial_rotor_speed_frac=0.8,
        compensating_tilt_rad=math.radians(2.0),
    )
    by = {v.name: v for v in read_model_description(str(out)).modelVariables}
    assert float(by["position_x_m"].start) == 1.5 and float(by["latitude_rad"].start) == params.latitude_rad
    assert by["rotor_model"].start in ("true", True)
    rows = cosimulate(out, tmp_path / "unzip", samples, log.dt_s)
    outs = outputs_from_rows(replay_rows(samples, params, dt_s=log.dt_s))
    ref = np.array([[getattr(o, n) for n in REAL_OUTPUTS] + [o.regime, o.tumbled] for o in outs])
    worst, where = _max_diff(rows, ref)
    assert worst <= 1e-9, where
    assert np.array_equal(rows[:, -2:], ref[:, -2:])
    # a parameter the master sets overrides its start value
    rows2 = cosimulate(out, tmp_path / "unzip2", samples, log.dt_s, parameters={"rotor_model": False})
    ref2 = python_rows(samples, log.dt_s, replace(params, rotor_model=False))
    assert _max_diff(rows2, ref2)[0] <= 1e-9
    assert _max_diff(rows2, rows)[0] > 1e-4  # the rotor's slow start made a difference


def test_a_nan_input_is_refused_with_an_error_and_the_step_can_be_retried(flight, fmu_path, tmp_path, capsys):
    log, samples = flight
    dt = log.dt_s
    m = Master(fmu_path, tmp_path / "unzip")
    rows = [m.start(samples[0])]
    for k in range(1, 700):
        rows.append(m.step((k - 1) * dt, dt, samples[k]))
    before = m.outputs()
    bad = samples[700]._replace(roll_rad=math.nan)
    with pytest.raises(FMICallException) as exc:
        m.step(699 * dt, dt, bad)
    assert exc.value.status == 2  # fmi2Discard: pythonfmu's status for a refused step
    out = capsys.readouterr().out
    assert "[ERROR]" in out and "input roll_rad = nan: expected a finite number" in out
    after = m.outputs()
    assert after == before and all(math.isfinite(v) for v in after[: len(REAL_OUTPUTS)])  # no NaN out
    # a master that carries on as if the step had been taken is refused too (no silent gap)
    with pytest.raises(FMICallException):
        m.step(700 * dt, dt, samples[701])
    out = capsys.readouterr().out
    assert "the instrument is at t =" in out
    # retried from where it stopped, with good inputs, the run is the logged one
    for k in range(700, len(samples)):
        rows.append(m.step((k - 1) * dt, dt, samples[k]))
    m.close()
    worst, where = _max_diff(np.array(rows, dtype=float), log_rows(log))
    assert worst <= 1e-9, where


def test_the_refusal_names_the_input(fmu_path, tmp_path, capsys):
    m = Master(fmu_path, tmp_path / "unzip")
    level = FdmSample(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, -9.8), 83.0, 2000.0, 0.0, 0.0, 1.0)
    m.start(level)
    m.fmu.setReal([m.vr["suction_inhg"]], [math.inf])
    with pytest.raises(FMICallException):
        m.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert "input suction_inhg = inf: expected a finite number" in capsys.readouterr().out
    m.close()


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("eps_per_s", -1.0, "HorizonParams.eps_per_s: got -1.0"),
        ("roll_rad", math.nan, "input roll_rad = nan"),
    ],
)
def test_bad_parameters_or_initial_inputs_refuse_every_step(fmu_path, tmp_path, capsys, name, value, message):
    # logged as an error at the initialization, then every step refused (no Python exception
    # leaves the FMU: pythonfmu would report fmi2Fatal and free the instance's objects twice)
    m = Master(fmu_path, tmp_path / "unzip", {name: value})
    m.fmu.exitInitializationMode()
    out = capsys.readouterr().out
    assert "[ERROR] the initialization failed: " in out and message in out
    for _ in range(2):
        with pytest.raises(FMICallException) as exc:
            m.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
        assert exc.value.status == 2
        assert message in capsys.readouterr().out
    m.close()


def test_instances_in_one_process(fmu_path, tmp_path):
    # pythonfmu 0.7.0's loader frees the entry module's namespace by the second instance unless
    # the module makes up for it (fmu.py): many in turn, and two at once with their own parameters
    d = tmp_path / "unzip"
    level = FdmSample(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 2.0, -9.8), 83.0, 2000.0, 0.0, 0.0, 1.0)
    for _ in range(20):
        m = Master(fmu_path, d)
        m.start(level)
        m.step(0.0, 0.01, level)
        m.close()
    a, b = Master(fmu_path, d, {"eps_per_s": 0.1}), Master(fmu_path, d, {"eps_per_s": 0.2})
    a.start(level), b.start(level)
    for k in range(50):
        ya, yb = a.step(k * 0.01, 0.01, level), b.step(k * 0.01, 0.01, level)
    a.close(), b.close()
    tilt = REAL_OUTPUTS.index("tilt_rad")
    assert yb[tilt] == pytest.approx(2 * ya[tilt], rel=1e-6)  # saturated erection eps * alpha


def test_fmpy_simulate_fmu_with_an_input_table(flight, fmu_path):
    # fmpy's own simulation loop sets each row's inputs at the step's start: the FMU then gives
    # the indication one communication step late (its first step holding the first inputs)
    log, samples = flight
    n = 240
    table = np.zeros(n, dtype=[("time", float), *((name, float) for name in FED)])
    table["time"] = np.arange(n) * log.dt_s
    for k in range(n):
        table[k] = (table["time"][k], *_inputs(samples[k]))
    res = fmpy.simulate_fmu(
        str(fmu_path),
        start_time=0.0,
        stop_time=(n - 1) * log.dt_s,
        output_interval=log.dt_s,
        input=table,
        output=REAL_OUTPUTS,
    )
    assert len(res) == n
    late = python_rows([samples[0], *samples[: n - 1]], log.dt_s, HorizonParams())
    got = np.column_stack([res[name] for name in REAL_OUTPUTS])
    assert np.max(np.abs(got - late[:, : len(REAL_OUTPUTS)])) <= 1e-9


def test_the_fmu_brings_its_own_pythonfmu(fmu_path, tmp_path):
    # where the FMU runs, pythonfmu need not be installed (the FMU puts its own copy first on
    # sys.path): a broken pythonfmu on the path is never imported; without horizon_plugin the
    # instantiation fails and says what is missing
    fake = tmp_path / "fake" / "pythonfmu"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ImportError('the installed pythonfmu was imported')\n")
    script = tmp_path / "run.py"
    script.write_text(
        "import sys\n"
        "from fmpy import simulate_fmu\n"
        "if sys.argv[2] == 'hide':\n"
        "    import importlib.abc\n"
        "    class Hide(importlib.abc.MetaPathFinder):\n"
        "        def find_spec(self, name, path=None, target=None):\n"
        "            if name.split('.')[0] == 'horizon_plugin':\n"
        "                raise ModuleNotFoundError(f'No module named {name!r}')\n"
        "    sys.meta_path.insert(0, Hide())\n"
        "r = simulate_fmu(sys.argv[1], stop_time=1.0, output=['tilt_rad'], debug_logging=True)\n"
        "print('tilt', float(r['tilt_rad'][-1]))\n"
    )
    env_path = f"{tmp_path / 'fake'}"
    ok = subprocess.run(
        [sys.executable, str(script), str(fmu_path), "keep"],
        capture_output=True,
        text=True,
        env={"PYTHONPATH": env_path, "PATH": "/usr/bin:/bin"},
        timeout=120,
    )
    assert ok.returncode == 0, ok.stdout + ok.stderr
    assert "tilt 0.0" in ok.stdout
    hidden = subprocess.run(
        [sys.executable, str(script), str(fmu_path), "hide"],
        capture_output=True,
        text=True,
        env={"PATH": "/usr/bin:/bin"},
        timeout=120,
    )
    assert hidden.returncode != 0
    assert "install horizon_plugin in the Python that runs the FMU" in hidden.stdout + hidden.stderr


def test_export_fmu_on_the_command_line(tmp_path):
    out = tmp_path / "gyro_horizon.fmu"
    p = horizon("export-fmu", "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith(f"wrote {out} (") and "horizon_plugin installed" in p.stdout
    assert validate_fmu(str(out)) == []
    first = out.read_bytes()
    again = horizon("export-fmu", "--out", str(out), "--eps-per-s", "0.2")
    assert again.returncode == 2 and len(again.stderr.strip().splitlines()) == 1
    assert "exists; pass --force" in again.stderr and out.read_bytes() == first
    forced = horizon("export-fmu", "--out", str(out), "--eps-per-s", "0.2", "--force")
    assert forced.returncode == 0, forced.stderr
    by = {v.name: v for v in read_model_description(str(out)).modelVariables}
    assert float(by["eps_per_s"].start) == 0.2
    assert sorted(tmp_path.iterdir()) == [out]  # no temporary folder or file left


@pytest.mark.parametrize(
    ("args", "words"),
    [
        (["--eps-per-s", "-1"], "--eps-per-s"),
        (["--alpha-deg", "90"], "--alpha-deg"),
        (["--position", "HORIZON"], "needs an aircraft"),
        (["--inertial-rotation"], "--latitude-deg"),
        (["--suction-inhg", "3"], "without --rotor"),
        (["--compensating-tilt-deg", "45"], "--compensating-tilt-deg"),
        (["--position=1,2"], "--position"),
        (["--out", "gyro.txt"], "ending in .fmu"),
        (["--out", "missing/gyro.fmu"], "does not exist"),
        (["--out", "."], "is a directory"),
    ],
)
def test_bad_export_fmu_options_exit_2_in_one_line_and_write_nothing(tmp_path, args, words):
    out = ["--out", "gyro_horizon.fmu"] if "--out" not in args else []
    p = horizon("export-fmu", *out, *args)
    assert p.returncode == 2, p.stdout + p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and words in p.stderr, p.stderr
    assert p.stderr.startswith("horizon")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_build_leaves_nothing(tmp_path, monkeypatch):
    from pythonfmu import FmuBuilder

    from horizon_plugin.core.errors import HorizonError

    def broken(*args, **kwargs):
        raise RuntimeError("the build broke")

    monkeypatch.setattr(FmuBuilder, "build_FMU", broken)
    with pytest.raises(RuntimeError, match="the build broke"):
        export_fmu(tmp_path / "gyro_horizon.fmu")
    assert list(tmp_path.iterdir()) == []
    monkeypatch.setitem(sys.modules, "pythonfmu", None)  # not installed
    with pytest.raises(HorizonError, match=r"pip install 'horizon_plugin\[fmu\]'"):
        export_fmu(tmp_path / "gyro_horizon.fmu")
    assert list(tmp_path.iterdir()) == []


# -- hostile calls: FMI 2.0's state machine, causality and timing --------------------------------
#: pythonfmu 0.7.0's library returns fmi2Discard for a refused step and fmi2OK for any other call
#: that returns (it has no fmi2Error): a refusal is an fmi2Error log message, and an illegal call
#: other than a step puts the FMU in FMI's error state, where every later step is refused.
DISCARD = 2
LEVEL = FdmSample(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, (0.0, 0.0, -9.8), 83.0, 2000.0, 0.0, 0.0, 1.0)
SIDE = LEVEL._replace(specific_force_body_m_s2=(0.0, 2.0, -9.8))
#: The longest step of the paper's instrument: 0.1 over eps = 1/12 s^-1.
MAX_STEP_S = 0.1 / (1.0 / 12.0)


def _errors(capsys) -> str:
    """The FMU's fmi2Error messages logged since the last call (fmpy prints them)."""
    return "\n".join(line for line in capsys.readouterr().out.splitlines() if "[ERROR]" in line)


def _refused_step(m: Master, t_s: float, h_s: float) -> None:
    with pytest.raises(FMICallException) as exc:
        m.fmu.doStep(currentCommunicationPoint=t_s, communicationStepSize=h_s)
    assert exc.value.status == DISCARD


def _raw(fmu_path: Path, unzip: Path) -> tuple[FMU2Slave, dict[str, int]]:
    """The FMU instantiated (logging on), nothing else called."""
    md = read_model_description(str(fmu_path))
    if not unzip.exists():
        extract(str(fmu_path), unzipdir=str(unzip))
    fmu = FMU2Slave(
        guid=md.guid, unzipDirectory=str(unzip), modelIdentifier="gyro_horizon", instanceName="horizon"
    )
    fmu.instantiate(loggingOn=True)
    return fmu, {v.name: v.valueReference for v in md.modelVariables}


@pytest.mark.parametrize("h_s", [1e6, 60.0, 1.3, 0.0, -0.01, math.inf])
def test_a_step_out_of_bounds_is_refused_and_can_be_retried_shorter(fmu_path, tmp_path, capsys, h_s):
    # h = 1e6 s gave a 1.53 rad tilt, h = 60 s flipped the roll error's sign (eps h = 5: RK4's
    # decay factor 13.7 instead of exp(-5)); the bound is 0.1 / eps (1.2 s here)
    m = Master(fmu_path, tmp_path / "unzip")
    m.start(SIDE)
    before = m.outputs()
    capsys.readouterr()
    _refused_step(m, 0.0, h_s)
    out = _errors(capsys)
    assert "step at t = 0.0 s refused: " in out
    if math.isfinite(h_s):
        assert f"a step of {h_s!r} s: expected > 0 s and at most {MAX_STEP_S!r} s" in out
    else:
        assert "expected finite times" in out
    assert m.outputs() == before
    assert m.step(0.0, MAX_STEP_S, SIDE) != before  # the longest step is taken
    m.close()


def test_steps_at_the_bound_stay_close_to_the_fine_steps(fmu_path, tmp_path):
    # 50 steps of 1.2 s against 7,200 of 1/120 s on a held 2 m/s^2 side force (through the
    # saturated erection and into the linear decay): the same tilt to 1e-7 rad
    coarse, fine = Master(fmu_path, tmp_path / "unzip"), Master(fmu_path, tmp_path / "unzip")
    coarse.start(SIDE), fine.start(SIDE)
    for k in range(50):
        a = coarse.step(k * MAX_STEP_S, MAX_STEP_S, SIDE)
    for k in range(7200):
        b = fine.step(k / 120.0, 1.0 / 120.0, SIDE)
    coarse.close(), fine.close()
    tilt = REAL_OUTPUTS.index("tilt_rad")
    assert 0.05 < b[tilt] < 0.25
    assert abs(a[tilt] - b[tilt]) < 1e-7, (a[tilt], b[tilt])


@pytest.mark.parametrize(
    ("parameters", "max_s"),
    [({"eps_per_s": 0.2}, 0.5), ({"eps_per_s": 0.01}, MAX_STEP_S), ({"rotor_model": True}, MAX_STEP_S / 2)],
)
def test_the_step_bound_follows_the_erection_constant(fmu_path, tmp_path, capsys, parameters, max_s):
    m = Master(fmu_path, tmp_path / "unzip", parameters)
    m.start(LEVEL)
    capsys.readouterr()
    _refused_step(m, 0.0, max_s * 1.001)
    assert f"at most {max_s!r} s" in _errors(capsys)
    m.step(0.0, max_s, LEVEL)
    m.close()


@pytest.mark.parametrize(
    ("t_s", "h_s", "words"),
    [
        (math.nan, 0.01, "communication point nan s"),
        (0.0, math.nan, "step nan s"),
        (0.5, 0.01, "the instrument is at t = 0.0 s"),
        (-0.01, 0.01, "the instrument is at t = 0.0 s"),
    ],
)
def test_a_communication_point_that_is_nan_or_not_the_last_end_is_refused(
    fmu_path, tmp_path, capsys, t_s, h_s, words
):
    # canGetAndSetFMUstate is false: each step must start where the last one ended (to 1e-9 relative)
    m = Master(fmu_path, tmp_path / "unzip")
    m.start(SIDE)
    capsys.readouterr()
    _refused_step(m, t_s, h_s)
    assert words in _errors(capsys)
    for k in range(3):  # and every later time is judged against the instrument's own
        m.step(k * 0.01, 0.01, SIDE)
    _refused_step(m, math.nan, 0.01)
    m.close()


def test_a_nan_start_time_puts_the_fmu_in_the_error_state(fmu_path, tmp_path, capsys):
    fmu, _ = _raw(fmu_path, tmp_path / "unzip")
    fmu.setupExperiment(startTime=math.nan)  # fmi2OK: pythonfmu has no other status for it
    assert "fmi2SetupExperiment refused: start time nan s, expected a finite time" in _errors(capsys)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    with pytest.raises(FMICallException) as exc:
        fmu.doStep(currentCommunicationPoint=math.nan, communicationStepSize=0.01)
    assert exc.value.status == DISCARD
    out = _errors(capsys)
    assert out.count("the FMU is in the error state since: fmi2SetupExperiment refused: start time nan") == 3
    fmu.freeInstance()


def test_a_step_past_the_stop_time_is_refused(fmu_path, tmp_path, capsys):
    fmu, _ = _raw(fmu_path, tmp_path / "unzip")
    fmu.setupExperiment(startTime=1.0, stopTime=1.02)
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    fmu.doStep(currentCommunicationPoint=1.0, communicationStepSize=0.01)
    fmu.doStep(currentCommunicationPoint=1.01, communicationStepSize=0.01)
    with pytest.raises(FMICallException) as exc:
        fmu.doStep(currentCommunicationPoint=1.02, communicationStepSize=0.01)
    assert exc.value.status == DISCARD
    assert "a step to t = 1.03 s, past the stop time 1.02 s" in _errors(capsys)
    fmu.terminate()
    fmu.freeInstance()


@pytest.mark.parametrize("when", ["instantiated", "initialization", "terminated"])
def test_a_step_out_of_step_mode_is_refused(fmu_path, tmp_path, capsys, when):
    fmu, vr = _raw(fmu_path, tmp_path / "unzip")
    state = {"instantiated": "instantiated", "initialization": "initialization mode"}.get(when, when)
    if when != "instantiated":
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
    if when == "terminated":
        fmu.exitInitializationMode()
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
        fmu.terminate()
    tilt = fmu.getReal([vr["tilt_rad"]])
    capsys.readouterr()
    with pytest.raises(FMICallException) as exc:
        fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    assert exc.value.status == DISCARD
    assert f"fmi2DoStep refused: called in the {state} state, allowed in step mode only" in _errors(capsys)
    assert fmu.getReal([vr["tilt_rad"]]) == tilt  # nothing stepped
    fmu.freeInstance()


@pytest.mark.parametrize(
    ("calls", "words"),
    [
        (
            ["enterInitializationMode"],
            "fmi2EnterInitializationMode refused: fmi2SetupExperiment was not called",
        ),
        (["exitInitializationMode"], "fmi2ExitInitializationMode refused: called in the instantiated state"),
        (
            ["setupExperiment", "enterInitializationMode", "setupExperiment"],
            "fmi2SetupExperiment refused: called in the initialization mode state",
        ),
        (
            ["setupExperiment", "enterInitializationMode", "enterInitializationMode"],
            "fmi2EnterInitializationMode refused: called in the initialization mode state",
        ),
        (
            [
                "setupExperiment",
                "enterInitializationMode",
                "exitInitializationMode",
                "exitInitializationMode",
            ],
            "fmi2ExitInitializationMode refused: called in the step mode state",
        ),
        (
            ["setupExperiment", "enterInitializationMode", "terminate"],
            "fmi2Terminate refused: called in the initialization mode state",
        ),
        (
            [
                "setupExperiment",
                "enterInitializationMode",
                "exitInitializationMode",
                "terminate",
                "terminate",
            ],
            "fmi2Terminate refused: called in the terminated state",
        ),
    ],
)
def test_calls_out_of_their_state_are_refused(fmu_path, tmp_path, capsys, calls, words):
    fmu, _ = _raw(fmu_path, tmp_path / "unzip")
    for call in calls:
        getattr(fmu, call)()
    assert words in _errors(capsys)
    fmu.freeInstance()


@pytest.mark.parametrize(
    ("kind", "name", "value", "words"),
    [
        (
            "Real",
            "roll_error_rad",
            -5.0,
            "roll_error_rad (value reference {vr}) keeps {kept!r}: an output, set by the FMU only",
        ),
        (
            "Real",
            "eps_per_s",
            -5.0,
            "eps_per_s (value reference {vr}) keeps {kept!r}: a fixed parameter, set before "
            "fmi2ExitInitializationMode only",
        ),
        (
            "Boolean",
            "rotor_model",
            True,
            "rotor_model (value reference {vr}) keeps {kept!r}: a fixed parameter",
        ),
        ("Boolean", "tumbled", True, "tumbled (value reference {vr}) keeps {kept!r}: an output"),
        ("Integer", "regime", 3, "regime (value reference {vr}) keeps {kept!r}: an output"),
        ("Real", "rotor_model", 1.0, "rotor_model (value reference {vr}) is not a Real"),
        ("Real", 999, 1.0, "no variable has value reference 999"),
    ],
)
def test_a_variable_set_against_its_causality_is_refused(
    fmu_path, tmp_path, capsys, kind, name, value, words
):
    # e.g. eps_per_s set to -5 after the initialization: fmi2GetReal reported -5 while the
    # instrument used 1/12; now the value is kept, the error logged and the next step refused
    m = Master(fmu_path, tmp_path / "unzip")
    m.start(SIDE)
    m.step(0.0, 0.01, SIDE)
    vr = m.vr.get(name, name)
    get = getattr(m.fmu, f"get{kind}")
    kept = get([vr])[0] if name in m.vr and m.md.modelVariables[vr].type == kind else None
    kept = bool(kept) if kind == "Boolean" else kept  # fmpy gives a Boolean as 0 or 1
    capsys.readouterr()
    getattr(m.fmu, f"set{kind}")([vr], [value])  # fmi2OK: pythonfmu has no other status for it
    first = _errors(capsys)
    assert f"fmi2Set{kind} refused: " + words.format(vr=vr, kept=kept) in first
    if name in m.vr and m.md.modelVariables[vr].type == kind:
        assert get([vr])[0] == kept
    _refused_step(m, 0.01, 0.01)
    assert "the FMU is in the error state since: " + first.split("] ", 1)[1] in _errors(capsys)
    m.close()


def test_outputs_are_refused_in_initialization_mode_and_a_set_is_all_or_nothing(fmu_path, tmp_path, capsys):
    m = Master(fmu_path, tmp_path / "unzip")
    m.fmu.setReal([m.vr["roll_rad"], m.vr["tilt_rad"]], [0.3, 1.0])
    assert "fmi2SetReal refused: tilt_rad (value reference" in _errors(capsys)
    assert m.fmu.getReal([m.vr["roll_rad"], m.vr["tilt_rad"]]) == [0.0, 0.0]  # neither was set
    m.fmu.exitInitializationMode()
    assert "fmi2ExitInitializationMode refused: the FMU is in the error state" in _errors(capsys)
    m.fmu.freeInstance()


def test_a_bad_get_and_saved_states_are_refused(fmu_path, tmp_path, capsys):
    m = Master(fmu_path, tmp_path / "unzip")
    m.start(LEVEL)
    assert math.isnan(m.fmu.getReal([999])[0])
    assert "fmi2GetReal refused: no variable has value reference 999" in _errors(capsys)
    m.fmu.reset()  # a new instance: out of the error state
    m.fmu.setupExperiment(startTime=0.0)
    m.fmu.enterInitializationMode()
    m.fmu.exitInitializationMode()
    m.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    state = m.fmu.getFMUstate()  # offered by pythonfmu's library though the FMU declares none
    assert "fmi2GetFMUstate refused: the FMU cannot save its state (canGetAndSetFMUstate false)" in _errors(
        capsys
    )
    m.fmu.freeFMUstate(state)
    _refused_step(m, 0.01, 0.01)
    m.close()


@pytest.mark.xfail(strict=True, reason="pythonfmu 0.7.0's fmi2FreeInstance deletes the instance it is given")
def test_a_second_free_instance_is_harmless(fmu_path, tmp_path):
    # the second call frees the C++ instance again before any Python runs (glibc aborts: "double
    # free or corruption"); nothing in the slave can see it, so the master must not make it
    script = tmp_path / "free_twice.py"
    script.write_text(
        "import sys\n"
        "from fmpy import extract, read_model_description\n"
        "from fmpy.fmi2 import FMU2Slave\n"
        "md = read_model_description(sys.argv[1])\n"
        "fmu = FMU2Slave(guid=md.guid, unzipDirectory=extract(sys.argv[1]), modelIdentifier='gyro_horizon')\n"
        "fmu.instantiate()\n"
        "fmu.freeInstance()\n"
        "print('freed once', flush=True)\n"
        "fmu.fmi2FreeInstance(fmu.component)\n"
    )
    p = subprocess.run(
        [sys.executable, str(script), str(fmu_path)], capture_output=True, text=True, timeout=120
    )
    assert "freed once" in p.stdout, p.stderr
    assert p.returncode == 0, p.stderr
