"""Bad input raises, with the key in the message: the same checks and messages as the
command (`slamlab validate`), naming <dict> where a file's path would be."""

import copy
import json

import numpy as np
import pytest

from conftest import MRCLAM_CUT, SCENARIOS, cli

import slamlab


@pytest.fixture
def seed_slam():
    return json.loads((SCENARIOS / "seed-slam.json").read_text())


def mutate(d, path, value):
    d = copy.deepcopy(d)
    node = d
    for key in path[:-1]:
        node = node[key]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return d


BAD = [
    (("robot", "speed"), -0.1, "robot.speed"),
    (("robot", "control_noise_std"), [0.005], "robot.control_noise_std"),
    (("sensor", "noise_std", 1), -0.01, "sensor.noise_std[1]"),
    (("landmarks", 2), [0.9], "landmarks[2]"),
    (("mode",), "mapping", "mode"),
    (("filters",), ["ekf", "kalman"], "filters[1]"),
    (("robot", "wheels"), 4, "robot.wheels"),
    (("dt",), "fast", "dt"),
]


@pytest.mark.parametrize("path,value,key", BAD, ids=[b[2] for b in BAD])
def test_bad_dict_raises_naming_the_key(tmp_path, seed_slam, path, value, key):
    bad = mutate(seed_slam, path, value)
    with pytest.raises(slamlab.ScenarioError) as e:
        slamlab.Scenario.from_dict(bad)
    message = str(e.value)
    assert message.startswith(f"<dict>: {key}: expected "), message
    assert isinstance(e.value, ValueError)
    # The command's message for the same file, with the file's path for <dict>.
    f = tmp_path / "bad.json"
    f.write_text(json.dumps(bad))
    p = cli("validate", f, check=False)
    assert p.returncode == 2
    assert p.stderr.strip().endswith(message.replace("<dict>", str(f), 1)), p.stderr


def test_from_file_names_the_file(tmp_path):
    f = tmp_path / "broken.json"
    f.write_text('{"mode": "slam", "landmarks": [[0, 1]],')
    with pytest.raises(slamlab.ScenarioError, match=f"^{f}: "):
        slamlab.Scenario.from_file(str(f))
    with pytest.raises(slamlab.ScenarioError, match="missing.json: expected a readable"):
        slamlab.Scenario.from_file(str(tmp_path / "missing.json"))


def test_dict_of_non_json_values_raises(seed_slam):
    with pytest.raises(slamlab.ScenarioError, match="^<dict>: expected JSON values"):
        slamlab.Scenario.from_dict(mutate(seed_slam, ("seed",), object()))
    with pytest.raises(slamlab.ScenarioError, match="^<dict>: expected JSON values"):
        slamlab.Scenario.from_dict(mutate(seed_slam, ("dt",), float("nan")))
    with pytest.raises(slamlab.ScenarioError, match="^<dict>: expected a dict"):
        slamlab.Scenario.from_dict([1, 2])


def test_dict_equals_file(seed_slam):
    """A dict with a file's content runs as the file does."""
    a = slamlab.run(slamlab.Scenario.from_dict(seed_slam))
    b = slamlab.run(slamlab.Scenario.from_file(str(SCENARIOS / "seed-slam.json")))
    assert np.array_equal(a.filters["ekf"].mean, b.filters["ekf"].mean)
    assert slamlab.Scenario.from_dict(mutate(seed_slam, ("name",), KeyError)).name == "dict"


def test_run_overrides_are_checked():
    s = slamlab.Scenario.from_file(str(SCENARIOS / "seed-localization.json"))
    with pytest.raises(ValueError, match="^filters: expected one of .*found 'kalman'"):
        slamlab.run(s, filters=["kalman"])
    with pytest.raises(ValueError, match="^filters: 'fastslam1' does not solve localization"):
        slamlab.run(s, filters=["fastslam1"])
    with pytest.raises(ValueError, match="^filters: 'ekf' is listed twice"):
        slamlab.run(s, filters=["ekf", "ekf"])
    with pytest.raises(ValueError, match="^seed: expected an integer >= 0"):
        slamlab.run(s, seed=-1)


def test_estimator_input_is_checked():
    with pytest.raises(ValueError, match="kalman"):
        slamlab.make_estimator("kalman")
    with pytest.raises(ValueError, match="^wheels: not a setting"):
        slamlab.make_estimator("ekf", wheels=4)
    with pytest.raises(ValueError, match=r"particles count: expected an integer >= 1"):
        slamlab.make_estimator("pf", problem="localization", particle_count=0)
    with pytest.raises(ValueError, match="^problem: expected slam or localization"):
        slamlab.make_estimator("ekf", problem="mapping")
    ekf = slamlab.make_estimator("ekf", problem="slam", sensor_cov=np.diag([0.01, 0.01]))
    with pytest.raises(ValueError, match=r"^sightings: expected shape \(K, 3\) or \(K, 4\)"):
        ekf.update([[1.0, 2.0]])
    with pytest.raises(ValueError, match=r"^sightings\[0\]: id: expected an integer, found 1.5"):
        ekf.update([[1.5, 2.0, 0.1]])
    with pytest.raises(ValueError, match=r"^sightings\[1\]: expected a finite range"):
        ekf.update([[1, 2.0, 0.1], [2, float("nan"), 0.0]])
    with pytest.raises(ValueError, match="^dt: expected a finite number > 0, found -0.1"):
        ekf.predict((0.1, 0.0), -0.1)
    with pytest.raises(ValueError, match=r"^u: expected \(v_mps, omega_radps\)"):
        ekf.predict((0.1,), 0.1)
    assert np.array_equal(ekf.mean, [0.0, 0.0, 0.0])  # nothing was applied


def test_numerical_failure_raises():
    """A covariance that is not positive definite fails the update: EstimatorError with the
    operation and the estimator's reason, never a silent NaN."""
    ekf = slamlab.make_estimator("ekf", problem="localization", known_map=[[1, 1.0, 0.0]],
                                 initial_cov=np.diag([0.01, 0.01, 0.01]),
                                 sensor_cov=np.diag([-1.0, -1.0]))
    with pytest.raises(slamlab.EstimatorError, match="^update: "):
        ekf.update([[1, 1.0, 0.0]])
    assert np.all(np.isfinite(ekf.mean))


def test_bad_dataset_names_the_file(tmp_path):
    with pytest.raises(slamlab.ReplayInputError, match=str(tmp_path)):
        slamlab.mrclam.load(str(tmp_path), 1)
    with pytest.raises(ValueError, match="^robot: expected 1 to 5, found 6"):
        slamlab.mrclam.load(str(MRCLAM_CUT), 6)
    rec = slamlab.mrclam.load(str(MRCLAM_CUT), 3)
    with pytest.raises(ValueError, match="^mode: expected slam or localization"):
        slamlab.replay(rec, mode="mapping")
