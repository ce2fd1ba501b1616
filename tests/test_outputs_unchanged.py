"""A change of the code's shape changes no output: every command's files and ``--json`` objects are
byte for byte those of the code before it, made on this machine in this run (no stored hash, so
it holds on any CPU)."""

from __future__ import annotations

import io
import subprocess
import tarfile

import pytest
from helpers import REPO, tool

#: The last commit before the package was arranged in layer folders: the behaviour to keep.
BASELINE = "cd9859360e6c82b10ee4507dcb9578867e34306d"
#: The changes made on purpose since, each (old bytes, new bytes) in every output that holds them:
#: the options page's title named the issue it came from.
INTENDED = (
    (
        b"The instrument as it sits and spins (issue 16: replays with each option)",
        b"The instrument as it sits and spins: replays with each option",
    ),
)


def _baseline_tree(dest):
    """The baseline's tree extracted from git, or a skip where there is no history to read it from."""
    probe = subprocess.run(
        ["git", "-C", str(REPO), "cat-file", "-e", f"{BASELINE}^{{commit}}"], capture_output=True
    )
    if probe.returncode != 0:
        pytest.skip(f"commit {BASELINE[:10]} is not in this checkout's history (a shallow clone or no git)")
    archive = subprocess.run(
        ["git", "-C", str(REPO), "archive", BASELINE], capture_output=True, check=True
    ).stdout
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(dest, filter="tar")
    return dest


@pytest.mark.parametrize(
    "study", [False, pytest.param(True, marks=pytest.mark.slow)], ids=["commands", "study"]
)
def test_every_output_is_byte_identical_to_the_baselines(tmp_path, study):
    hashes = tool("output_hashes")
    old_code = _baseline_tree(tmp_path / "baseline")
    before = hashes.manifest(tmp_path / "before", old_code, study=study, replace=INTENDED)
    after = hashes.manifest(tmp_path / "after", REPO, study=study)
    assert len(after) >= (90 if study else 25), sorted(after)
    changed = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert not changed, f"outputs that differ from the baseline's: {changed}"
