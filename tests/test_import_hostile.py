"""``horizon import`` on hostile files: each refused in one line with exit status 2, bounded before
it is read whole, nothing left behind; a killed import's leftover removed by the next one.

Every file is built here, small (the size bound with a sparse file and a small limit)."""

from __future__ import annotations

import math
import os
import struct
import subprocess
import sys
import time

import numpy as np
import pytest
from flight_files import IMU_MSGDEF, POSE_MSGDEF, px4_flight, truth_to_px4, write_imu_mcap
from helpers import cli, horizon
from test_import import F_FRD, W_FRD, _constant, _known_ulog, _refused

from horizon_plugin.core.errors import UserInputError
from horizon_plugin.importers import flight_import
from horizon_plugin.importers.common import MAX_BODY_RATE_RAD_S, MAX_SPECIFIC_FORCE_M_S2

Q_XYZW = np.array([0.0, 0.0, 0.0, 1.0])


def _imu_mcap(path, n=100, gyro=None, accel=None):
    t_ns = 1_000_000_000 + np.arange(n, dtype=np.int64) * 4_000_000
    gyro = np.zeros((n, 3)) if gyro is None else gyro
    accel = _constant(n, np.array([0.0, 0.0, 9.8])) if accel is None else accel
    write_imu_mcap(path, t_ns, gyro, accel, np.tile(Q_XYZW, (n, 1)))


def _imu_payloads(n=50):
    """Valid CDR Imu messages (with the standard schema), to be written under another schema."""
    from mcap_ros2._dynamic import serialize_dynamic

    enc = serialize_dynamic("sensor_msgs/msg/Imu", IMU_MSGDEF)["sensor_msgs/msg/Imu"]
    out = []
    for k in range(n):
        v = {"x": 0.0, "y": 0.0, "z": 0.0}
        msg = {
            "header": {"stamp": {"sec": 1, "nanosec": k * 4_000_000}, "frame_id": "imu"},
            "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0},
            "orientation_covariance": [0.0] * 9,
            "angular_velocity": v,
            "angular_velocity_covariance": [0.0] * 9,
            "linear_acceleration": {"x": 0.0, "y": 0.0, "z": 9.8},
            "linear_acceleration_covariance": [0.0] * 9,
        }
        out.append(enc(msg))
    return out


def _schema_mcap(path, schema_text: str) -> None:
    from mcap.writer import Writer

    with open(path, "wb") as fh:
        w = Writer(fh)
        w.start(profile="ros2", library="test")
        sid = w.register_schema("sensor_msgs/msg/Imu", "ros2msg", schema_text.encode())
        cid = w.register_channel("/imu", "cdr", sid)
        for k, data in enumerate(_imu_payloads()):
            t = 1_000_000_000 + k * 4_000_000
            w.add_message(cid, log_time=t, data=data, publish_time=t)
        w.finish()


# -- ROS 2 MCAP ---------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("schema", "expected"),
    [
        (POSE_MSGDEF, "has no field orientation.w"),  # a wrong schema: a PoseStamped's
        (IMU_MSGDEF.replace("geometry_msgs/Vector3 linear_acceleration\n", ""), "linear_acceleration"),
        (
            "std_msgs/Header header\nsensor_msgs/Imu inner\n" + IMU_MSGDEF.split("\n", 1)[1],
            "sensor_msgs/msg/Imu",
        ),
        ("float64 bad-name!\n", "schema cannot be parsed"),
        (IMU_MSGDEF.replace("float64 x\nfloat64 y\nfloat64 z", "string x\nstring y\nstring z"), "expected"),
    ],
    ids=["wrong", "partial", "recursive", "unparseable", "strings"],
)
def test_an_imu_schema_that_is_not_an_imus_is_one_line(tmp_path, schema, expected):
    src = tmp_path / "schema.mcap"
    _schema_mcap(src, schema)
    _refused(tmp_path, src, expected, "/imu")


def test_an_mcap_of_only_the_magic_is_a_truncated_mcap(tmp_path):
    src = tmp_path / "magic.mcap"
    src.write_bytes(b"\x89MCAP0\r\n")
    _refused(tmp_path, src, "truncated MCAP", "smallest MCAP")


def test_every_flipped_bit_of_an_mcap_is_refused_or_changes_nothing(tmp_path):
    good = tmp_path / "good.mcap"
    _imu_mcap(good, n=60, gyro=_constant(60, np.array([0.01, 0.02, 0.03])))
    ref = flight_import.read_flight(good)
    data = good.read_bytes()
    rng = np.random.default_rng(7)
    bad = tmp_path / "bad.mcap"
    outcomes = {"refused": 0, "same": 0}
    for pos in rng.choice(len(data), size=150, replace=False):
        flipped = bytearray(data)
        flipped[pos] ^= 1 << int(rng.integers(8))
        bad.write_bytes(bytes(flipped))
        try:
            got = flight_import.read_flight(bad)
        except UserInputError as exc:
            assert "\n" not in str(exc) and str(bad) in str(exc)
            outcomes["refused"] += 1
            continue
        for a, b in zip(ref.instrument_streams.values(), got.instrument_streams.values(), strict=True):
            assert np.array_equal(a.t_ns, b.t_ns) and np.array_equal(a.values, b.values), pos
        outcomes["same"] += 1
    # the bytes that change nothing are those the import does not use: the message indexes, the
    # header's profile and library, a chunk's start and end times (the CRCs cover the rest)
    assert outcomes["refused"] > 50 and outcomes["same"] > 0, outcomes
    # and through the command line: one line, exit 2 (a flip inside the compressed chunk)
    chunk = data.index(b"zstd") + 40
    flipped = bytearray(data)
    flipped[chunk] ^= 0x10
    bad.write_bytes(bytes(flipped))
    _refused(tmp_path, bad, "MCAP")


@pytest.mark.parametrize("value", [1e6, 1e30, 1e300])
def test_imu_values_beyond_any_imus_range_are_refused(tmp_path, value):
    n = 60
    gyro = np.zeros((n, 3))
    gyro[20, 0] = value
    src = tmp_path / "fast.mcap"
    _imu_mcap(src, n, gyro=gyro)
    _refused(tmp_path, src, "angular_velocity sample 20", f"at most {MAX_BODY_RATE_RAD_S:.6g} rad/s")
    accel = _constant(n, np.array([0.0, 0.0, 9.8]))
    accel[5, 2] = value
    _imu_mcap(src, n, accel=accel)
    _refused(tmp_path, src, "linear_acceleration sample 5", f"at most {MAX_SPECIFIC_FORCE_M_S2:.6g} m/s^2")


def test_a_ulog_imu_of_3e38_is_refused(tmp_path):
    n = 50
    t_us = np.arange(n, dtype=np.int64) * 4000
    gyro = _constant(n, W_FRD)
    gyro[9, 2] = 3e38
    src = tmp_path / "fast.ulg"
    px4_flight(src, t_us, gyro, _constant(n, F_FRD), truth_to_px4(np.zeros(n), np.zeros(n), np.zeros(n)))
    _refused(tmp_path, src, "sensor_combined.gyro_rad sample 9", "rad/s in magnitude")


def test_timestamps_beyond_int64_ns_are_refused(tmp_path):
    n = 50
    t_us = 2**62 + np.arange(n, dtype=np.int64) * 4000
    src = tmp_path / "late.ulg"
    q = truth_to_px4(np.zeros(n), np.zeros(n), np.zeros(n))
    px4_flight(src, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q)
    _refused(tmp_path, src, "sensor_combined.timestamp sample 0", "expected a time from 0 to below")


def test_pitch_at_exactly_90_degrees_is_refused_not_a_huge_heading_rate(tmp_path):
    n = 100
    t_us = np.arange(n, dtype=np.int64) * 4000
    q = truth_to_px4(np.zeros(n), np.full(n, math.pi / 2), np.zeros(n))
    src = tmp_path / "vertical.ulg"
    px4_flight(src, t_us, _constant(n, W_FRD), _constant(n, F_FRD), q)
    _refused(tmp_path, src, "the heading rate is", "pitch 90.000 deg", "away from vertical pitch")


# -- PX4 ULog -------------------------------------------------------------------------------------
def test_a_ulog_format_that_nests_itself_is_refused(tmp_path):
    src = tmp_path / "nested.ulg"
    # written by hand: write_ulog cannot lay out a type that contains itself
    out = bytearray(b"ULog\x01\x12\x35\x01" + struct.pack("<Q", 0))
    for kind, payload in (
        ("B", bytes(40)),
        ("F", b"loop_msg:uint64_t timestamp;loop_msg inner;"),
        ("A", struct.pack("<BH", 0, 0) + b"loop_msg"),
        ("D", struct.pack("<HQ", 0, 1)),
    ):
        out += struct.pack("<HB", len(payload), ord(kind)) + payload
    src.write_bytes(bytes(out))
    _refused(tmp_path, src, "format 'loop_msg' nests itself", "loop_msg -> loop_msg")


def test_a_ulog_cut_at_a_message_boundary_before_its_data_is_truncated(tmp_path):
    whole = tmp_path / "whole.ulg"
    _known_ulog(whole)
    data = whole.read_bytes()
    # the definitions end at the first add_logged message: cut there, a whole message before it
    pos, end = 16, 16
    while pos < len(data):
        size, kind = struct.unpack_from("<HB", data, pos)
        if kind == ord("A"):
            end = pos
            break
        pos += 3 + size
    cut = tmp_path / "cut.ulg"
    cut.write_bytes(data[:end])
    _refused(tmp_path, cut, "truncated ULog", "before its data")


def test_a_ulog_of_empty_messages_is_refused_at_the_first(tmp_path):
    src = tmp_path / "empty.ulg"
    src.write_bytes(b"ULog\x01\x12\x35\x01" + bytes(8) + struct.pack("<HB", 0, ord("I")) * 100_000)
    _refused(tmp_path, src, "corrupt ULog", "message 1 at byte 16", "size 0")


def test_the_step_bound_applies_while_reading(tmp_path):
    ulg = tmp_path / "long.ulg"
    _known_ulog(ulg, n=500)
    _refused(
        tmp_path, ulg, "sensor_combined has more than 40 samples", "--max-steps", args=("--max-steps", "10")
    )
    mc = tmp_path / "long.mcap"
    _imu_mcap(mc, n=500)
    _refused(tmp_path, mc, "/imu has more than 40 messages", "--max-steps", args=("--max-steps", "10"))


def test_a_file_above_the_size_limit_is_refused_before_it_is_read(tmp_path):
    big = tmp_path / "big.ulg"
    with open(big, "wb") as fh:  # sparse: the ULog header, then a hole past the default limit
        fh.write(b"ULog\x01\x12\x35\x01" + bytes(8))
        fh.truncate(flight_import.MAX_FILE_BYTES + 1)
    _refused(
        tmp_path, big, f"more than the limit of {flight_import.MAX_FILE_BYTES} bytes", "--max-file-bytes"
    )
    small = tmp_path / "small.mcap"
    _imu_mcap(small)
    with pytest.raises(UserInputError, match="more than the limit of 1000 bytes"):
        flight_import.import_flight(small, tmp_path / "o.mcap", max_file_bytes=1000)
    assert not (tmp_path / "o.mcap").exists()
    # the message's fix, followed: the option raises the limit
    p = cli("import", str(small), "--out", str(tmp_path / "o.mcap"), "--max-file-bytes", "1000")
    assert p.returncode == 2 and "pass --max-file-bytes N" in p.stderr, p.stderr
    size = small.stat().st_size
    ok = cli("import", str(small), "--out", str(tmp_path / "o.mcap"), "--max-file-bytes", str(size))
    assert ok.returncode == 0 and (tmp_path / "o.mcap").is_file(), ok.stderr


# -- a killed import's leftovers ---------------------------------------------------------------
def _dead_pid() -> int:
    p = subprocess.Popen([sys.executable, "-c", "pass"])
    p.wait()
    return p.pid


def test_a_killed_imports_partial_log_is_removed_and_said_so(tmp_path):
    src = tmp_path / "known.ulg"
    _known_ulog(src)
    out = tmp_path / "flight.mcap"
    left = tmp_path / f".flight.{_dead_pid()}.partial.mcap.partial"
    left.write_bytes(bytes(5000))
    p = cli("import", str(src), "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert f"removed {left.name} (5000 bytes)" in p.stdout and not left.exists() and out.exists()
    # one whose process still runs (this one) is another import writing the same log now: refused to
    # an import in a process of its own
    live = tmp_path / f".flight.{os.getpid()}.partial.mcap.partial"
    live.write_bytes(b"x")
    p = horizon("import", str(src), "--out", str(out), "--force")
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert f"process {os.getpid()} is writing it now" in p.stderr and live.exists()


def test_a_sigkilled_import_leaves_a_partial_the_next_import_removes(tmp_path):
    n = 250 * 120  # 120 s at 250 Hz: long enough to be killed while it writes
    src = tmp_path / "long.mcap"
    _imu_mcap(src, n=n)
    out = tmp_path / "flight.mcap"
    cmd = [sys.executable, "-m", "horizon_plugin", "import", str(src), "--out", str(out)]
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while time.time() < deadline and not list(tmp_path.glob(".flight.*.partial*")):
        time.sleep(0.05)
    p.kill()
    p.wait()
    left = list(tmp_path.glob(".flight.*.partial*"))
    if not left:
        pytest.skip("the import finished before it could be killed")
    assert not out.exists()
    p = cli("import", str(src), "--out", str(out))
    assert p.returncode == 0, p.stderr
    assert "removed" in p.stdout and not list(tmp_path.glob(".flight.*.partial*"))
