"""An estimator driven step by step from Python, with the setup and the inputs of a run,
gives what run() gives, bit for bit: predict(u_k, t_k - t_{k-1}) then update(scan_k) at
every step k > 0, update(scan_0) at the start (src/record/run_loop.cpp, feed_estimator)."""

import numpy as np
import pytest

from conftest import SCENARIOS

import slamlab

# The smoother is left out: what run() records for it is its final solve over the whole run
# (Estimator::finish), not the estimate it gives step by step
# (tests/smoother/test_graph_smoother.cpp checks that one).
SMOOTHERS = {"graph"}
CASES = [(mode, name) for mode, scenario in [("slam", "seed-slam"),
                                             ("localization", "seed-localization")]
         for name in slamlab.estimator_names()
         if mode in slamlab.estimator_info(name)["problems"] and name not in SMOOTHERS]


@pytest.fixture(scope="module")
def runs():
    out = {}
    for mode, scenario in [("slam", "seed-slam"), ("localization", "seed-localization")]:
        s = slamlab.Scenario.from_file(str(SCENARIOS / f"{scenario}.json"))
        names = [n for n in slamlab.estimator_names()
                 if mode in slamlab.estimator_info(n)["problems"]]
        out[mode] = (s, slamlab.run(s, filters=names))
    return out


def drive(estimator, result):
    means, covs = [], []
    for k in range(result.steps):
        if k > 0:
            estimator.predict(result.commands[k], result.t_s[k] - result.t_s[k - 1])
        estimator.update(result.scan(k))
        means.append(estimator.mean)
        covs.append(estimator.covariance)
    return np.array(means), np.array(covs)


@pytest.mark.parametrize("mode,name", CASES, ids=[f"{m}-{n}" for m, n in CASES])
def test_step_by_step_equals_run(runs, mode, name):
    scenario, result = runs[mode]
    track = result.filters[name]
    assert track.status == "ok"
    estimator = slamlab.make_estimator(name, scenario.estimator_setup(name))
    assert estimator.name == name
    means, covs = drive(estimator, result)
    assert np.array_equal(means, track.mean)
    assert np.array_equal(covs, track.covariance)
    if mode == "slam":
        final = track.landmarks
        now = estimator.landmarks
        assert np.array_equal(now["id"], final["id"])
        assert np.array_equal(now["mean"], final["mean"])
        assert np.array_equal(now["covariance"], final["covariance"])


def test_setup_keywords_change_the_estimator(runs):
    """A setting given as a keyword reaches the estimator: a smaller sensor noise makes the
    EKF trust the sightings more, so its covariance after the first update shrinks."""
    scenario, result = runs["localization"]
    base = scenario.estimator_setup("ekf")
    plain = slamlab.make_estimator("ekf", base)
    sharp = slamlab.make_estimator("ekf", base, sensor_cov=base.sensor_cov / 100.0)
    for e in (plain, sharp):
        e.predict(result.commands[1], result.t_s[1] - result.t_s[0])
        e.update(result.scan(1))
    assert len(result.scan(1)) > 0
    assert np.trace(sharp.covariance) < np.trace(plain.covariance)
    assert base.sensor_cov[0, 0] == scenario.estimator_setup("ekf").sensor_cov[0, 0]


def test_estimator_from_keywords_only():
    """A filter built without a scenario: an EKF localizing against one landmark straight
    ahead. Its heading and range residual move the mean toward the sighting."""
    ekf = slamlab.make_estimator(
        "ekf", problem="localization", initial_cov=np.diag([0.1, 0.1, 0.01]),
        control_cov=np.diag([0.01, 0.001]), process_cov=np.diag([1e-4, 1e-4, 1e-5]),
        sensor_cov=np.diag([0.01, 0.001]), known_map=[[1, 5.0, 0.0]])
    assert np.array_equal(ekf.mean, [0.0, 0.0, 0.0])
    ekf.update([[1, 4.5, 0.0]])  # the landmark looks nearer: the robot is further along x
    assert ekf.mean[0] > 0.3
    assert abs(ekf.mean[1]) < 1e-12
    assert ekf.last_nis is not None and ekf.last_nis > 0.0
    nu, S = ekf.last_innovation
    assert nu.shape == (2,) and S.shape == (2, 2)
    assert nu[0] == pytest.approx(-0.5)
