"""The co-simulation's compiled row step against its per-step callback, on real JSBSim runs.

Both producers (``flight/lean.py``: ``compiled_blocks`` on ``row_step.cosim_row``, and
``step_blocks``, which steps an instrument object on the step's sample) feed the one loop, and
the compiled one must be a faster way of doing the same thing: every number it logs or keeps is
the per-step one's, bit for bit, and its log file is the same file byte for byte. Tolerances are
therefore zero.
"""

from __future__ import annotations

import io
import math

import numpy as np
import pytest
from helpers import SCRIPTS

from horizon_plugin import flight
from horizon_plugin.analysis.runs import fly
from horizon_plugin.instrument.compiled import CompiledGyroHorizon
from horizon_plugin.instrument.gyro import HorizonParams
from horizon_plugin.instrument.kernel import COMPILED
from horizon_plugin.instrument.rows import ROW, ROW_SIZE, outputs_from_rows, samples_from_rows, step_row
from horizon_plugin.log import read_log
from horizon_plugin.log.writer import LogWriter
from horizon_plugin.loop.row_step import cosim_row, set_scale
from horizon_plugin.loop.runner import Collector

pytestmark = pytest.mark.skipif(not COMPILED, reason="the lean loop runs on the compiled step")

SCRIPT = SCRIPTS / "turn_entry_25deg_1s_case_b.xml"


@pytest.fixture(scope="module")
def both(tmp_path_factory: pytest.TempPathFactory) -> dict[bool, tuple[flight.CosimResult, bytes]]:
    """The 25 deg case-b roll-in, 12 s, flown by each loop with a log and everything kept."""
    tmp = tmp_path_factory.mktemp("lean")
    out = {}
    for lean in (True, False):
        path = tmp / f"lean_{lean}.mcap"
        with flight.Cosim(SCRIPT, duration_s=12.0) as c:
            res = fly(c, path, keep_all=True, lean=lean)
        out[lean] = (res, path.read_bytes())
    return out


def test_lean_loop_keeps_and_logs_what_the_general_loop_does(both: dict) -> None:
    (lean, lean_log), (general, general_log) = both[True], both[False]
    a, b = lean.collector, general.collector
    assert a.rows.shape == b.rows.shape == (12 * 120, ROW_SIZE)
    assert np.array_equal(a.rows, b.rows)
    assert a.fdm == b.fdm and a.out == b.out  # the objects rebuilt from the rows are the general loop's
    assert lean.summary == general.summary
    assert lean_log == general_log


def test_the_lean_run_publishes_the_last_indication() -> None:
    """After the run the property tree holds the last step's indication, as the tree's publisher sets it."""
    with flight.Cosim(SCRIPT, duration_s=6.5) as c:
        res = c.run(None, keep_all=True)
        last = res.collector.out[-1]
        fdm = c.fdm
        assert fdm["instrumentation/gyro-horizon/indicated-roll-rad"] == last.indicated_roll_rad
        assert fdm["instrumentation/gyro-horizon/tilt-deg"] == last.tilt_rad * (1.0 / (math.pi / 180))
        assert fdm["instrumentation/gyro-horizon/serviceable"] == (0.0 if last.tumbled else 1.0)


def test_a_run_that_keeps_nothing_reads_only_the_inputs_and_summarizes_alike(both: dict) -> None:
    with flight.Cosim(SCRIPT, duration_s=12.0) as c:
        lite = c.run(None)
    assert lite.summary == both[True][0].summary


def test_block_writes_give_one_file_for_any_block_size() -> None:
    """LogWriter.write_block closes its chunks at the same steps however the blocks fall (one row too)."""
    with flight.Cosim(SCRIPT, duration_s=4.0) as c:
        res = c.run(None, keep_all=True)
    rows = res.collector.rows
    files = []
    for sizes in (None, [7], [50, 130], [1000]):
        buf = io.BytesIO()
        w = LogWriter(None, res.run, stream=buf)
        if sizes is None:
            for k, (f, o) in enumerate(zip(res.collector.fdm, res.collector.out)):
                w.write_block(k, np.array([step_row(f, o)]))
        else:
            k, j = 0, 0
            while k < len(rows):
                n = sizes[j % len(sizes)]
                w.write_block(k, rows[k : k + n])
                k, j = k + n, j + 1
        w.close()
        files.append(buf.getvalue())
    assert all(f == files[0] for f in files[1:])


def test_rows_and_objects_convert_both_ways(both: dict) -> None:
    c = both[False][0].collector
    rows = np.array([step_row(f, o) for f, o in zip(c.fdm, c.out)])
    assert samples_from_rows(rows) == c.fdm and outputs_from_rows(rows) == c.out


def _row_call(ws: np.ndarray, block: np.ndarray, **over: float) -> tuple[float, ...]:
    raw = dict(roll=0.1, pitch=0.05, heading=1.0, p=0.0, q=0.0, r=0.0, psi_dot=0.01, tas=800.0,
               altitude=5000.0, alpha=0.05, beta=0.0, load_factor=1.0, fx=10.0, fy=0.0, fz=-3000.0,
               mass=90.0, aileron=0.0, elevator=0.0, rudder=0.0, throttle=0.8)  # fmt: skip
    raw.update(over)
    return cosim_row(ws, block, 1, *raw.values(), math.nan)


def test_row_step_status_names_what_the_caller_must_do() -> None:
    """1: the state is not finite; 2: the instrument refuses its inputs; 3: near the ground."""
    inst = CompiledGyroHorizon(HorizonParams())
    ws, block = inst.workspace, np.zeros((4, ROW_SIZE))
    set_scale(ws, np.ones(16), 100.0, 1 / 120, 4)
    before = ws.copy()
    assert _row_call(ws, block, roll=math.nan)[0] == 1.0
    assert _row_call(ws, block, fz=math.inf)[0] == 2.0
    assert np.array_equal(ws, before)  # refused steps leave the state as it was
    assert block[1, ROW["t_s"]] == 1 / 120  # the refused step's sample is in its row, for the message
    assert _row_call(ws, block, altitude=50.0)[0] == 3.0
    r = _row_call(ws, block)
    assert r[0] == 0.0 and block[1, ROW["indicated_roll_rad"]] == r[3]


def test_collector_keeps_the_summary_columns_of_blocks(both: dict) -> None:
    general = both[False][0].collector
    col = Collector()
    col.write_block(0, general.rows)
    assert np.array_equal(col.t_s, np.asarray(general.t_s)) and np.array_equal(col.tilt_rad, general.tilt_rad)


def test_the_lean_log_reads_back(both: dict, tmp_path) -> None:
    path = tmp_path / "lean.mcap"
    path.write_bytes(both[True][1])
    log = read_log(path)
    rows = both[True][0].collector.rows
    assert np.array_equal(log.topic("/horizon")["tilt_rad"], rows[:, ROW["tilt_rad"]])
    assert np.array_equal(log.topic("/fdm")["altitude_m"], rows[:, ROW["altitude_m"]])


class _FailsOnSecondBlock:
    def __init__(self) -> None:
        self.blocks = 0

    def write_block(self, first_step: int, rows: np.ndarray) -> None:
        self.blocks += 1
        if self.blocks == 2:
            raise OSError("disk full")


def test_a_failing_sink_stops_the_run_and_the_others_keep_whole_steps_once() -> None:
    """A sink's failure ends the loop; a sink before it got each block once, none twice."""
    from horizon_plugin.flight.lean import compiled_blocks
    from horizon_plugin.flight.tree import StateNodes
    from horizon_plugin.instrument.compiled import make_instrument
    from horizon_plugin.loop.runner import drive

    with flight.Cosim(SCRIPT, duration_s=5.0) as c:
        c.load()
        col, bad = Collector(keep_all=True), _FailsOnSecondBlock()
        inst = make_instrument(c.params)
        assert isinstance(inst, CompiledGyroHorizon)
        with pytest.raises(OSError, match="disk full"):
            drive(compiled_blocks(c, StateNodes(c.fdm), inst), [col, bad])
    assert bad.blocks == 2
    assert len(col.rows) == 240 and np.array_equal(col.t_s, np.arange(240) * (1 / 120))


@pytest.mark.parametrize("logged", [False, True])
def test_a_diverging_flight_is_one_line_whether_logged_or_not(tmp_path, logged) -> None:
    """A NaN the lite step does not read (the wind, so TAS and alpha) still ends the run as the
    per-step callback ends it: 'the flight diverged', one line, exit 1."""
    from helpers import INIT_FILE, horizon

    src = SCRIPT.read_text()
    bad = """
    <event name="bad wind">
      <condition logic="AND">
        simulation/sim-time-sec ge 2.5
        ap/armed eq 1
      </condition>
      <set name="atmosphere/wind-north-fps" value="1e300"/>
    </event>
  </run>"""
    (tmp_path / "nan_wind.xml").write_text(src.replace("  </run>", bad))
    (tmp_path / INIT_FILE.name).write_text(INIT_FILE.read_text())
    out = ["--out", str(tmp_path / "x.mcap")] if logged else []
    p = horizon("run", str(tmp_path / "nan_wind.xml"), *out)
    assert p.returncode == 1 and "Traceback" not in p.stderr, p.stderr
    assert (
        len(p.stderr.strip().splitlines()) == 1 and "the flight diverged (NaN state) at t = 2.50" in p.stderr
    )
    for lean in (True, False):
        with flight.Cosim(tmp_path / "nan_wind.xml") as c, pytest.raises(Exception) as e:
            fly(c, tmp_path / f"y{lean}.mcap" if logged else None, lean=lean)
        assert "the flight diverged (NaN state) at t = 2.50" in str(e.value)


def test_a_collectors_rows_are_not_stale_after_a_further_block(both: dict) -> None:
    general = both[False][0].collector
    col = Collector(keep_all=True)
    col.write_block(0, general.rows[:1])
    assert len(col.rows) == 1 and col.out == general.out[:1]
    col.write_block(1, general.rows[1:5])
    assert len(col.rows) == 5 and col.out == general.out[:5]  # not a stale copy
    assert col.fdm == general.fdm[:5]
