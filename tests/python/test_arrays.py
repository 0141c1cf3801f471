"""The arrays have the documented shapes, dtypes and units, and are views of the run's memory
(read-only, alive as long as any of them is)."""

import gc
import math

import numpy as np
import pytest

from conftest import SCENARIOS

import slamlab


@pytest.fixture(scope="module")
def slam():
    s = slamlab.Scenario.from_file(str(SCENARIOS / "seed-slam.json"))
    return s, slamlab.run(s)


def test_shapes_and_units(slam):
    s, r = slam
    n = r.steps
    assert r.mode == "slam" and r.seed == 1 and r.dt_s == s.dt_s == 0.1
    assert r.t_s.shape == (n,) and r.t_s.dtype == np.float64
    # Seconds, one control period per step from t = 0.
    assert r.t_s[0] == 0.0
    assert np.allclose(np.diff(r.t_s), s.dt_s)
    assert r.true_pose.shape == (n, 3)
    assert r.commands.shape == (n, 2)
    # Metres and radians: the robot starts at the origin, heading wrapped to (-pi, pi],
    # commanded at the scenario's speed (m/s) within its turn-rate limit (rad/s).
    assert np.array_equal(r.true_pose[0], [0.0, 0.0, 0.0])
    assert np.all(np.abs(r.true_pose[:, 2]) <= math.pi)
    assert np.all(r.commands[1:, 0] == 0.1)
    assert np.all(np.abs(r.commands[1:, 1]) <= 1.0)
    # Sightings: (id, range_m, bearing_rad, signature) within the sensor's reach of 0.5 m.
    scans = [r.scan(k) for k in range(n)]
    assert all(z.shape[1] == 4 for z in scans)
    all_z = np.concatenate(scans)
    assert 0 < len(all_z) and np.all(all_z[:, 1] <= 0.5 + 0.05)
    assert np.all(np.abs(all_z[:, 2]) <= math.pi)
    assert np.array_equal(r.true_landmarks, s.landmarks)
    assert r.true_landmarks.shape == (6, 3)
    assert r.waypoints_m.shape == (10, 2)
    for name, t in r.filters.items():
        assert t.steps == n
        assert t.mean.shape == (n, 3) and t.covariance.shape == (n, 3, 3)
        assert t.nees.shape == (n,) and t.nis.shape == (n,) and t.nis_dof.shape == (n,)
        assert np.array_equal(t.covariance, np.transpose(t.covariance, (0, 2, 1)))
        # Position error in metres of the order of the sensor noise (1 cm), as metrics says.
        err = np.hypot(*(t.mean[:, :2] - r.true_pose[:, :2]).T)
        assert math.sqrt(np.mean(err ** 2)) == pytest.approx(
            r.metrics["filters"][name]["position_rmse_m"], rel=1e-12)
        lm = t.landmarks
        assert lm["mean"].shape == (6, 2) and lm["covariance"].shape == (6, 2, 2)
        table = t.landmark_table
        assert set(table) >= {"id", "true_x", "true_y", "est_x", "est_y", "error_m"}
        assert np.allclose(table["error_m"], np.hypot(table["est_x"] - table["true_x"],
                                                      table["est_y"] - table["true_y"]))


def test_nees_matches_its_definition(slam):
    """Track.nees is e^T P^-1 e of the pose error (heading wrapped) and the covariance
    views, element for element: the (n, 3, 3) layout is the filter's."""
    _, r = slam
    t = r.filters["ekf"]
    for k in range(1, r.steps, 37):
        e = r.true_pose[k] - t.mean[k]
        e[2] = (e[2] + math.pi) % (2 * math.pi) - math.pi
        assert e @ np.linalg.solve(t.covariance[k], e) == pytest.approx(t.nees[k], rel=1e-9)


def test_views_share_memory_and_are_read_only(slam):
    _, r = slam
    t = r.filters["ekf"]
    a, b = t.mean, t.mean
    assert np.shares_memory(a, b)  # one buffer, no copy per access
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    for view in (r.t_s, r.true_pose, r.commands, t.covariance, t.nees):
        assert not view.flags.owndata and not view.flags.writeable


def test_views_outlive_the_result():
    r = slamlab.run(slamlab.Scenario.from_file(str(SCENARIOS / "seed-localization.json")))
    mean = r.filters["ekf"].mean
    expected = mean.copy()
    del r
    gc.collect()
    slamlab.run(slamlab.Scenario.from_file(str(SCENARIOS / "seed-slam.json")))  # reuse memory
    assert np.array_equal(mean, expected)


def test_localization_has_no_map():
    r = slamlab.run(slamlab.Scenario.from_file(str(SCENARIOS / "seed-localization.json")))
    t = r.filters["ekf"]
    assert r.mode == "localization"
    assert t.landmarks["mean"].shape == (0, 2)
    assert r.metrics["filters"]["ekf"]["landmark_rmse_m"] is None


def test_recording_arrays():
    from conftest import MRCLAM_CUT

    rec = slamlab.mrclam.load(str(MRCLAM_CUT), 3)
    assert rec.controls.ndim == 2 and rec.controls.shape[1] == 3
    assert rec.truth.shape[1] == 4 and rec.sightings.shape[1] == 5
    assert rec.landmarks.shape[1] == 3
    # Seconds from the start, in time order.
    for a in (rec.controls, rec.truth, rec.sightings):
        assert len(a) > 0 and np.all(np.diff(a[:, 0]) >= 0)
    assert set(rec.sightings[:, 1]) <= set(rec.landmarks[:, 0])
