"""slamlab from Python: the same simulator, estimators, metrics and report as the
``slamlab`` command, on the same core (a run here equals ``slamlab run`` bit for bit).

Run a scenario and read its results as numpy arrays::

    import slamlab
    r = slamlab.run(slamlab.Scenario.from_file("scenarios/seed-slam.json"))
    r.metrics["filters"]["ekf"]["position_rmse_m"]
    r.filters["ekf"].mean          # (N, 3) pose estimates, a view (no copy)
    slamlab.render(r, "out/seed-slam")   # frames, figures, report.html

Drive one estimator from your own loop::

    s = slamlab.Scenario.from_file("scenarios/seed-slam.json")
    ekf = slamlab.make_estimator("ekf", s.estimator_setup("ekf"))
    ekf.predict((0.5, 0.1), 0.1)
    ekf.update([[3, 2.0, 0.4]])    # (id, range_m, bearing_rad)
    ekf.mean, ekf.covariance

Units are SI and named in every docstring: metres, radians, seconds; poses are
(x_m, y_m, theta_rad) in the world frame, sightings (range_m, bearing_rad) in the robot's.
"""

import json as _json
from typing import Any, Iterable, Mapping, Optional

from . import _slamlab
from . import mrclam
from ._slamlab import (
    Estimator,
    EstimatorError,
    EstimatorSetup,
    Recording,
    ReplayInputError,
    Result,
    Scenario,
    ScenarioError,
    Track,
    chi_square_quantile,
    estimator_info,
    estimator_names,
)

__all__ = [
    "Estimator",
    "EstimatorError",
    "EstimatorSetup",
    "Recording",
    "ReplayInputError",
    "Result",
    "Scenario",
    "ScenarioError",
    "Track",
    "chi_square_quantile",
    "estimator_info",
    "estimator_names",
    "make_estimator",
    "mrclam",
    "render",
    "replay",
    "run",
]


# Help and reprs name the package users import, not its compiled part.
for _cls in (Estimator, EstimatorError, EstimatorSetup, Recording, ReplayInputError, Result,
             Scenario, ScenarioError, Track):
    _cls.__module__ = __name__
del _cls


def _scenario_from_dict(d: Mapping[str, Any], label: str = "<dict>") -> Scenario:
    """A scenario from a dict with the keys of a scenario file, checked as a file is:
    bad input raises ScenarioError naming ``label`` and the key, e.g.
    ``<dict>: robot.speed: expected a number > 0, found -1``. Without a "name" key the
    scenario is called "dict"."""
    if not isinstance(d, Mapping):
        raise ScenarioError(f"{label}: expected a dict with the scenario keys, found "
                            f"{type(d).__name__}")
    try:
        text = _json.dumps(d, allow_nan=False)
    except (TypeError, ValueError) as e:
        raise ScenarioError(f"{label}: expected JSON values (numbers, strings, lists, dicts), "
                            f"found {e}") from None
    s = Scenario.from_json(text, label)
    if "name" not in d:
        s._set_name("dict")
    return s


Scenario.from_dict = staticmethod(_scenario_from_dict)


def run(scenario: Scenario, filters: Optional[Iterable[str]] = None,
        seed: Optional[int] = None) -> Result:
    """Simulates the scenario once and runs every estimator on the same noise draws, as
    ``slamlab run SCENARIO --filters ... --seed ...`` does (the same numbers, bit for bit).

    filters: estimator names (default: the scenario's), checked as --filters is; seed:
    overrides the scenario's. Returns a Result; nothing is written (see render).
    Raises ValueError naming ``filters`` for an unknown, unsuitable or repeated name."""
    if isinstance(filters, str):
        filters = [f for f in filters.split(",") if f]
    if seed is not None and (isinstance(seed, bool) or not isinstance(seed, int) or seed < 0):
        raise ValueError(f"seed: expected an integer >= 0, found {seed!r}")
    return _slamlab._run(scenario, list(filters or []), seed)


def render(result: Result, out: str, frames: bool = True, every: int = 0, jobs: int = 2,
           view3d: Optional[bool] = None, camera: str = "fixed",
           progress: str = "never") -> None:
    """Writes the results, pictures and report of a run (or replay) into the folder ``out``,
    as ``slamlab run`` does: metrics.json, landmarks.csv, trajectory.csv, run.json, then
    frames/, figures/, the animation and report.html. The folder is written whole
    (staged, then renamed): a failure leaves the previous one as it was.

    frames: False draws no frames and no animation (figures, plots and the report are still
    written). every: a frame every K steps (0: the run's snapshot interval). jobs: PNG
    encoding threads. view3d: also the OpenGL 3-D view (None: the scenario's
    render.view3d). camera: 'fixed' or 'follow'. progress: 'auto', 'always' or 'never'
    (stderr)."""
    _slamlab._render(result, str(out), bool(frames), int(every), int(jobs), view3d, camera,
                     progress)


def replay(recording: Recording, mode: str = "localization",
           filters: Optional[Iterable[str]] = None, dead_reckoning: bool = True,
           every: int = 0) -> Result:
    """Runs estimators on a recording (slamlab.mrclam.load) with the fitted MRCLAM noise
    defaults, scored against its ground truth, as ``slamlab replay mrclam DIR --robot N``
    does. mode: 'localization' (known map) or 'slam'. filters: default ekf,ukf
    (localization) or ekf (slam); dead reckoning ('dr') runs beside them unless
    dead_reckoning is False. every: landmark snapshot interval (0: about 200)."""
    if isinstance(filters, str):
        filters = [f for f in filters.split(",") if f]
    return _slamlab._replay(recording, mode, list(filters or []), bool(dead_reckoning),
                            int(every))


def make_estimator(name: str, setup: Optional[EstimatorSetup] = None,
                   **settings: Any) -> Estimator:
    """Makes a registered estimator by name (slamlab.estimator_names()) from an
    EstimatorSetup, with any of its attributes given as keywords, e.g.
    ``make_estimator("pf", scenario.estimator_setup("pf"), particle_count=200)`` or
    ``make_estimator("ekf", problem="slam", initial_cov=..., control_cov=..., ...)``.
    Raises ValueError for an unknown name or setting, a problem the estimator does not
    solve, or an invalid setting (with the reason)."""
    s = EstimatorSetup() if setup is None else setup.copy()
    for key, value in settings.items():
        if key.startswith("_") or not hasattr(s, key) or callable(getattr(s, key)):
            raise ValueError(f"{key}: not a setting of EstimatorSetup")
        setattr(s, key, value)
    return Estimator(name, s)


def _setup_repr(s: EstimatorSetup) -> str:
    return (f"<slamlab.EstimatorSetup {s.problem}, association {s.association}, "
            f"seed {s.random_seed}>")


EstimatorSetup.__repr__ = _setup_repr

