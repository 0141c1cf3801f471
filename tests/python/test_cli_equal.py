"""Results from Python equal the slamlab command's, bit for bit: the same metrics.json (the
measured runtime aside), the same trajectory.csv and landmarks.csv bytes, and numpy arrays
equal to every number of run.json."""

import base64
import json
import shlex

import numpy as np
import pytest

from conftest import GOLDEN, MRCLAM_CUT, SCENARIOS, SOURCE_DIR, cli, read_csv, same_number, without_runtime

import slamlab


def packed(track, key, per_step):
    """A run.json track's base64 strings of little-endian float64, per_step of them a row."""
    raw = b"".join(base64.b64decode(chunk) for chunk in track[key])
    return np.frombuffer(raw, dtype="<f8").reshape(-1, per_step)


def pose_covariances(track):
    """run.json's pose covariances as (steps, 3, 3): the upper triangle when symmetric."""
    if not track["pose_cov_symmetric"]:
        return packed(track, "pose_cov_b64", 9).reshape(-1, 3, 3)
    upper = packed(track, "pose_cov_b64", 6)
    cov = np.empty((len(upper), 3, 3))
    for i, (r, c) in enumerate([(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]):
        cov[:, r, c] = cov[:, c, r] = upper[:, i]
    return cov


def every_estimator(mode):
    return [n for n in slamlab.estimator_names() if mode in slamlab.estimator_info(n)["problems"]]


# The shipped scenarios run by the command now: the two of the seed, one with clutter and data
# association (the EKF pairing by nearest neighbour, the UKF by JCBB, with pruning; its FastSLAM
# filters, slow, are held to the reference outputs below), and every registered estimator on
# one run of each mode.
LIVE_CASES = [
    ("seed-slam", None, None),
    ("seed-localization", None, None),
    ("slam-clutter", ["ekf", "ukf"], None),
    ("seed-slam", every_estimator("slam"), 7),
    ("seed-localization", every_estimator("localization"), 7),
]


@pytest.mark.parametrize("name,filters,seed", LIVE_CASES,
                         ids=[f"{c[0]}-{'-'.join(c[1]) if c[1] else 'scenario-filters'}"
                              for c in LIVE_CASES])
def test_run_equals_cli(tmp_path, name, filters, seed):
    path = SCENARIOS / f"{name}.json"
    args = ["run", path, "--out", tmp_path / "out", "--no-frames", "--progress", "never"]
    if filters:
        args += ["--filters", ",".join(filters)]
    if seed is not None:
        args += ["--seed", seed]
    cli(*args)
    out = tmp_path / "out"

    r = slamlab.run(slamlab.Scenario.from_file(str(path)), filters=filters, seed=seed)

    cli_metrics = json.loads((out / "metrics.json").read_text())
    assert without_runtime(r.metrics) == without_runtime(cli_metrics)
    assert r.trajectory_csv() == (out / "trajectory.csv").read_text()
    assert r.landmarks_csv() == (out / "landmarks.csv").read_text()

    # The arrays against the record the command wrote (doubles in round-trip form).
    record = json.loads((out / "run.json").read_text())
    steps = record["steps"]
    t_s = np.array([s["t"] for s in steps])
    true_pose = np.array([s["true_pose"] for s in steps])
    assert np.array_equal(r.t_s, t_s)
    assert np.array_equal(r.true_pose, true_pose)
    assert np.array_equal(r.commands, np.array([s["command"] for s in steps]))
    for k, s in enumerate(steps):
        assert np.array_equal(r.scan(k), np.array(s["scan"], dtype=float).reshape(-1, 4))
    assert list(r.filters) == [f["name"] for f in record["filters"]]
    for f in record["filters"]:
        track = r.filters[f["name"]]
        assert track.status == f["status"]
        assert np.array_equal(track.mean, packed(f, "mean_b64", 3))
        assert np.array_equal(track.covariance, pose_covariances(f))

    # NEES per step: the trajectory.csv column, bit for bit (empty there where undefined).
    rows = read_csv((out / "trajectory.csv").read_text())
    for fname, track in r.filters.items():
        nees = [float(row["nees"]) if row["nees"] else float("nan")
                for row in rows if row["filter"] == fname]
        assert len(nees) == track.steps
        assert all(same_number(a, b) for a, b in zip(track.nees, nees))


def golden_run_cases():
    cases = []
    for line in (GOLDEN / "cases.txt").read_text().splitlines():
        if not line or line.startswith("#"):
            continue
        name, command, *args = shlex.split(line.replace("{src}", str(SOURCE_DIR)))
        if command == "run":
            cases.append(pytest.param(name, args, id=name))
    return cases


@pytest.mark.parametrize("name,args", golden_run_cases())
def test_run_equals_golden(name, args):
    """Every shipped scenario: the reference outputs of the command (tests/data/golden,
    which tests/app/test_golden.cpp holds the command to)."""
    path, filters, seed = args[0], None, None
    rest = args[1:]
    while rest:
        key, value, *rest = rest
        if key == "--filters":
            filters = value.split(",")
        elif key == "--seed":
            seed = int(value)
        else:
            raise AssertionError(f"cases.txt: {name}: option {key} not known to this test")
    r = slamlab.run(slamlab.Scenario.from_file(path), filters=filters, seed=seed)
    folder = GOLDEN / name
    assert r.trajectory_csv() == (folder / "trajectory.csv").read_text()
    assert r.landmarks_csv() == (folder / "landmarks.csv").read_text()
    assert without_runtime(r.metrics) == without_runtime(
        json.loads((folder / "metrics.json").read_text()))


@pytest.mark.parametrize("mode", ["localization", "slam"])
def test_replay_equals_cli(tmp_path, mode):
    """slamlab.replay of an MRCLAM recording equals `slamlab replay mrclam`."""
    cli("replay", "mrclam", MRCLAM_CUT, "--robot", 3, "--mode", mode, "--out", tmp_path / "out",
        "--no-frames", "--progress", "never")
    out = tmp_path / "out"
    r = slamlab.replay(slamlab.mrclam.load(str(MRCLAM_CUT), 3), mode=mode)
    assert r.trajectory_csv() == (out / "trajectory.csv").read_text()
    assert without_runtime(r.metrics) == without_runtime(
        json.loads((out / "metrics.json").read_text()))
    record = json.loads((out / "run.json").read_text())
    for f in record["filters"]:
        assert np.array_equal(r.filters[f["name"]].mean, packed(f, "mean_b64", 3))
