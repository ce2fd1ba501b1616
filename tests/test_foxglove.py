"""The Foxglove layout against the logs the project writes, and the README's way of reading a log with
the mcap Python library.

Every message path in ``foxglove/horizon_layout.json`` must name a topic of a flown log and a field of
its messages: checked with the project's reader (the topic's columns) and with the ROS 2 decoder
Foxglove's own format rests on (``mcap_ros2``, each path walked down a decoded message to a number).
The math functions must be the ones Foxglove's current documentation lists (``.@degrees``, not the
old open-source Studio's ``.@rad2deg``). That Foxglove loads the file is not checked here."""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import pytest
from helpers import REPO, SCRIPTS

import horizon_plugin
from horizon_plugin import log as hlog

LAYOUT = REPO / "foxglove" / "horizon_layout.json"

#: FoxQL's scalar functions as docs.foxglove.dev lists them (Raw Messages panel, "FoxQL functions").
FOXQL_SCALAR_FUNCTIONS = frozenset(
    {"abs", "acos", "asin", "atan", "ceil", "cos", "degrees", "log", "log1p", "log2", "log10", "negative"}
    | {"radians", "round", "sign", "sin", "sqrt", "tan", "trunc"}
)
#: The panels the layout must hold (indicated and true attitude, errors, the 3-D frames).
PANELS = {"Plot!roll", "Plot!pitch", "Plot!errors", "Plot!tilt", "3D!attitude"}


@pytest.fixture(scope="module")
def flown(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A JSBSim flight's log (the 25 deg case-b entry, 8 s), as ``horizon run`` writes it."""
    path = tmp_path_factory.mktemp("fox") / "turn.mcap"
    horizon_plugin.run_script(SCRIPTS / "turn_entry_25deg_1s_case_b.xml", path, duration_s=8.0)
    return path


@pytest.fixture(scope="module")
def layout() -> dict:
    return json.loads(LAYOUT.read_text())


def _leaves(node) -> list[str]:
    if isinstance(node, str):
        return [node]
    return _leaves(node["first"]) + _leaves(node["second"])


def _message_paths(layout: dict) -> list[tuple[str, str]]:
    """(panel, message path) of every path the layout's panels read."""
    out = []
    for panel, cfg in layout["configById"].items():
        out += [(panel, p["value"]) for p in cfg.get("paths", [])]
        if cfg.get("topicPath"):
            out.append((panel, cfg["topicPath"]))
        out += [(panel, topic) for topic in cfg.get("topics", {})]
    return out


_PATH = re.compile(r"^(?P<topic>/[A-Za-z0-9_/]+)(?P<rest>(\.[A-Za-z0-9_@]+)*)$")


def _parse(path: str) -> tuple[str, list[str], list[str]]:
    """A message path's topic, fields and functions (the syntax the layout uses: no slices or filters)."""
    m = _PATH.match(path)
    assert m, f"{path!r}: not a plain topic.field[.@function] path (extend this test's parser)"
    parts = [p for p in m["rest"].split(".") if p]
    fields = [p for p in parts if not p.startswith("@")]
    functions = [p[1:] for p in parts if p.startswith("@")]
    assert parts[: len(fields)] == fields, f"{path!r}: a field after a function"
    return m["topic"], fields, functions


def test_the_layout_parses_and_places_every_panel_it_configures(layout):
    assert set(layout) >= {"configById", "layout", "globalVariables", "userNodes", "playbackConfig"}
    placed = _leaves(layout["layout"])
    assert sorted(placed) == sorted(layout["configById"]) and len(placed) == len(set(placed))
    assert set(layout["configById"]) >= PANELS
    values = {p for _, p in _message_paths(layout)}
    for topic, field in (("/fdm", "roll_rad"), ("/horizon", "indicated_roll_rad"), ("/fdm", "pitch_rad")):
        assert f"{topic}.{field}.@degrees" in values  # indicated and true attitude
    assert "/horizon.roll_error_rad.@degrees" in values and "/horizon.pitch_error_rad.@degrees" in values
    three_d = layout["configById"]["3D!attitude"]
    assert set(three_d["transforms"]) == {"frame:world", "frame:aircraft", "frame:gyro"}
    assert three_d["followTf"] == "world" and "/tf" in three_d["topics"]


def test_every_math_function_is_one_foxglove_documents(layout):
    for panel, path in _message_paths(layout):
        _topic, _fields, functions = _parse(path)
        assert "rad2deg" not in functions, (panel, path)
        assert set(functions) <= FOXQL_SCALAR_FUNCTIONS, (panel, path)
        if "degrees" in functions:  # radians to degrees: of a field in radians
            assert path.endswith("_rad.@degrees"), (panel, path)


def test_every_message_path_names_a_topic_and_field_of_a_flown_log(layout, flown):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    log = hlog.read_log(flown)
    first: dict[str, object] = {}
    schemas: dict[str, str] = {}
    with open(flown, "rb") as fh:
        reader = make_reader(fh, decoder_factories=[DecoderFactory()])
        for schema, channel, _message, msg in reader.iter_decoded_messages():
            if channel.topic not in first:
                first[channel.topic], schemas[channel.topic] = msg, schema.name
            if len(first) == 3:
                break
    for panel, path in _message_paths(layout):
        topic, fields, _functions = _parse(path)
        # the project's reader: the topic has messages, the field is a column (a vector: its x, y, z)
        assert log.message_counts.get(topic, 0) > 0, (panel, path)
        cols = log.topic(topic)
        if fields:
            name = ".".join(fields)
            assert name in cols or (fields[0] in cols and cols[fields[0]].ndim == 2), (
                panel,
                path,
                sorted(cols),
            )
        # the ROS 2 decoder: the path walks down a decoded message to a number
        value = first[topic]
        for f in fields:
            assert hasattr(value, f), (panel, path, f"{type(value).__name__} has no {f!r}")
            value = getattr(value, f)
        if panel.startswith(("Plot!", "StateTransitions!")):
            assert isinstance(value, (int, float, bool)), (panel, path, value)
    # the 3D panel's frames are the ones /tf carries, in Foxglove's own FrameTransform schema
    assert schemas["/tf"] == "foxglove_msgs/msg/FrameTransform"
    tf = log.topic("/tf")
    assert set(tf["parent_frame_id"]) == {"world"} and set(tf["child_frame_id"]) == {"aircraft", "gyro"}


def _readme_snippet() -> str:
    """The README's indented code block that reads a log with the mcap library."""
    lines = (REPO / "README.md").read_text().splitlines()
    start = lines.index("    from mcap.reader import make_reader")
    block = []
    for line in lines[start:]:
        if line and not line.startswith("    "):
            break
        block.append(line[4:])
    return "\n".join(block).strip() + "\n"


def test_the_readme_snippet_reads_a_log_with_the_mcap_library(flown):
    code = _readme_snippet()
    assert "DecoderFactory()" in code and len([ln for ln in code.splitlines() if ln.strip()]) <= 6
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code.replace('"turn.mcap"', repr(str(flown))), "README.md", "exec"), {})
    rows = [line.split() for line in out.getvalue().splitlines()]
    log = hlog.read_log(flown)
    hor, log_time_ns = log.topic("/horizon"), log.log_time_ns["/horizon"]
    n = len(hor["t_s"])
    assert len(rows) == n and n >= 8 * 120  # one line per step: 8 s at 120 Hz
    # the same numbers as the project's reader: the log time, E and the indicated bank
    for i in (0, n // 2, n - 1):
        t, tilt, roll = (float(v) for v in rows[i])
        assert t == log_time_ns[i] / 1e9  # the log's clock: integer ns, step * dt_ns
        assert (tilt, roll) == (hor["tilt_rad"][i], hor["indicated_roll_rad"][i])
