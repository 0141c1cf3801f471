"""slamlab from Python: the simulator, estimators, metrics and report of the slamlab command.

Shapes: N steps of a run (step 0 is the start), n steps a track ran (N unless it diverged),
L true landmarks, M mapped ones, K sightings of a scan. Units: m, rad, s; poses are
(x_m, y_m, theta_rad) in the world frame, sightings (id, range_m, bearing_rad[, signature]) in
the robot frame. Arrays of a Result are read-only views of its memory unless said otherwise.
"""

from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple

import numpy as np
import numpy.typing as npt

from . import mrclam as mrclam

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int32]

class ScenarioError(ValueError):
    """A bad scenario: the message names the file (or <dict>), the key as a JSON path, what was
    expected and what was found."""

class ReplayInputError(ValueError):
    """A missing or malformed dataset file: the message names the file and line."""

class EstimatorError(RuntimeError):
    """A predict or update that failed numerically."""

def estimator_names() -> List[str]:
    """Every registered estimator's name, in the order `slamlab --help` lists them."""

def chi_square_quantile(probability: float, dof: float) -> float:
    """x with P(X <= x) = probability for a chi-square of dof degrees of freedom."""

def estimator_info(name: str) -> Dict[str, Any]:
    """The registry's entry: {'name', 'problems', 'sample_based', 'description'}."""

class Scenario:
    """A scenario, read and checked as `slamlab validate` does."""
    @staticmethod
    def from_file(path: str) -> Scenario:
        """Reads a scenario file; ScenarioError names the file and the key."""
    @staticmethod
    def from_json(text: str, label: str = "<json>") -> Scenario:
        """From JSON text; `label` stands for the file in messages."""
    @staticmethod
    def from_dict(d: Mapping[str, Any], label: str = "<dict>") -> Scenario:
        """From a dict with the keys of a scenario file, with the same checks and messages
        (naming `label` as the file). Without a "name" key the scenario is called "dict"."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def mode(self) -> str:
        """'slam' or 'localization'."""
    @property
    def filters(self) -> List[str]: ...
    @property
    def seed(self) -> int: ...
    @property
    def dt_s(self) -> float:
        """Control period [s]."""
    @property
    def duration_s(self) -> float:
        """Duration limit [s]."""
    @property
    def source(self) -> str:
        """The file it was read from, or the label ('<dict>', '<json>')."""
    @property
    def text(self) -> str:
        """Its JSON text."""
    @property
    def landmarks(self) -> FloatArray:
        """The true map, (L, 3): id, x_m, y_m."""
    def estimator_setup(self, name: str) -> EstimatorSetup:
        """The setup run() builds the named estimator from."""

class Track:
    """What one estimator produced over a run."""
    @property
    def name(self) -> str: ...
    @property
    def status(self) -> str:
        """'ok' or 'diverged'."""
    @property
    def reason(self) -> str: ...
    @property
    def diverged_step(self) -> int:
        """-1 unless it diverged."""
    @property
    def association_method(self) -> str: ...
    @property
    def steps(self) -> int:
        """n, the steps it ran."""
    @property
    def mean(self) -> FloatArray:
        """(n, 3): x_m, y_m, theta_rad."""
    @property
    def covariance(self) -> FloatArray:
        """(n, 3, 3) on (x [m], y [m], theta [rad])."""
    @property
    def nees(self) -> FloatArray:
        """(n,) pose NEES (3 dof), NaN where undefined; empty without truth."""
    @property
    def nis(self) -> FloatArray:
        """(n,) NIS of each correction, NaN where none; empty without innovations."""
    @property
    def nis_dof(self) -> IntArray:
        """(n,) degrees of freedom of nis (2 per sighting applied)."""
    @property
    def landmarks(self) -> Dict[str, npt.NDArray[Any]]:
        """SLAM final map: id (M,), mean (M, 2) [m], covariance (M, 2, 2) [m^2],
        observations (M,), first_seen_step (M,)."""
    @property
    def landmark_table(self) -> Dict[str, npt.NDArray[Any]]:
        """True vs estimated landmarks (landmarks.csv, the report's Table 2): (L,) arrays id,
        true_x, true_y, mapped, est_x, est_y, error_m, std_x, std_y, observations,
        first_seen_step [m]."""
    @property
    def runtime_us_per_step(self) -> float: ...

class Result:
    """A finished run or replay."""
    @property
    def name(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def mode(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def dt_s(self) -> float: ...
    @property
    def steps(self) -> int:
        """N."""
    @property
    def snapshot_every(self) -> int: ...
    @property
    def t_s(self) -> FloatArray:
        """(N,) [s]."""
    @property
    def true_pose(self) -> FloatArray:
        """(N, 3): x_m, y_m, theta_rad."""
    @property
    def commands(self) -> FloatArray:
        """(N, 2): v_mps, omega_radps applied from step k-1 to k (row 0 unused)."""
    def scan(self, step: int) -> FloatArray:
        """(K, 4) copy: id, range_m, bearing_rad, signature."""
    @property
    def true_landmarks(self) -> FloatArray:
        """(L, 3) copy: id, x_m, y_m."""
    @property
    def waypoints_m(self) -> FloatArray:
        """(W, 2) [m]."""
    @property
    def parameters(self) -> List[Tuple[str, str]]: ...
    @property
    def filters(self) -> Dict[str, Track]: ...
    @property
    def metrics(self) -> Dict[str, Any]:
        """metrics.json as a dict, exactly as `slamlab run` writes it."""
    def metrics_json(self) -> str: ...
    def run_json(self) -> str: ...
    def trajectory_csv(self) -> str: ...
    def landmarks_csv(self) -> str: ...

class Recording:
    """Recorded robot data (slamlab.mrclam.load)."""
    @property
    def name(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def controls(self) -> FloatArray:
        """(C, 3): t_s, v_mps, omega_radps."""
    @property
    def truth(self) -> FloatArray:
        """(T, 4): t_s, x_m, y_m, theta_rad."""
    @property
    def sightings(self) -> FloatArray:
        """(S, 5): t_s, id, range_m, bearing_rad, signature."""
    @property
    def landmarks(self) -> FloatArray:
        """(L, 3): id, x_m, y_m."""
    @property
    def notes(self) -> List[Tuple[str, str]]: ...

class EstimatorSetup:
    """Everything an estimator is made from (core/estimator.hpp)."""
    problem: str
    initial_pose: FloatArray
    initial_cov: FloatArray
    control_cov: FloatArray
    process_cov: FloatArray
    sensor_cov: FloatArray
    known_map: FloatArray
    random_seed: int
    unscented: List[float]
    gate_probability: float
    gate_reopen_after: int
    association: str
    pairing_gate_probability: float
    new_landmark_probability: float
    use_signature: bool
    candidate_range_m: float
    sensor_range_m: float
    jcbb_max_nodes: int
    prune_misses: int
    particle_count: int
    resample_threshold: float
    confirm_sightings: int
    confirm_window_s: float
    def __init__(self) -> None: ...
    def copy(self) -> EstimatorSetup: ...

class Estimator:
    """One registered estimator, driven step by step."""
    def __init__(self, name: str, setup: EstimatorSetup) -> None: ...
    @property
    def name(self) -> str: ...
    def predict(self, u: Tuple[float, float], dt: float) -> None:
        """Predicts over dt [s] with u = (v_mps, omega_radps); EstimatorError on failure."""
    def update(self, sightings: npt.ArrayLike) -> None:
        """Corrects with (K, 3) or (K, 4) rows (id, range_m, bearing_rad[, signature])."""
    @property
    def mean(self) -> FloatArray:
        """(3,): x_m, y_m, theta_rad."""
    @property
    def covariance(self) -> FloatArray:
        """(3, 3)."""
    @property
    def landmark_count(self) -> int: ...
    @property
    def landmarks(self) -> Dict[str, npt.NDArray[Any]]: ...
    @property
    def samples(self) -> FloatArray:
        """(P, 4): x_m, y_m, theta_rad, weight."""
    @property
    def last_nis(self) -> Optional[float]: ...
    @property
    def last_innovation(self) -> Tuple[FloatArray, FloatArray]: ...

def make_estimator(name: str, setup: Optional[EstimatorSetup] = None,
                   **settings: Any) -> Estimator:
    """A registered estimator by name from a setup, any of whose attributes may be given
    as keywords."""

def run(scenario: Scenario, filters: Optional[Iterable[str]] = None,
        seed: Optional[int] = None) -> Result:
    """Simulates once and runs every estimator, as `slamlab run` does (bit for bit)."""

def render(result: Result, out: str, frames: bool = True, every: int = 0, jobs: int = 2,
           view3d: Optional[bool] = None, camera: str = "fixed",
           progress: str = "never") -> None:
    """Writes results, pictures and report.html into `out`, as `slamlab run` does."""

def replay(recording: Recording, mode: str = "localization",
           filters: Optional[Iterable[str]] = None, dead_reckoning: bool = True,
           every: int = 0) -> Result:
    """Runs estimators on a recording, as `slamlab replay mrclam` does."""
