"""Readers of the UTIAS MRCLAM dataset (Leung et al., IJRR 30(8), 2011)."""

from . import _slamlab


def load(dataset_dir: str, robot: int) -> "_slamlab.Recording":
    """Reads robot ``robot`` (1-5) of an MRCLAM dataset folder (Barcodes.dat,
    Landmark_Groundtruth.dat, RobotN_{Odometry,Measurement,Groundtruth}.dat) as
    ``slamlab replay mrclam`` does: barcodes mapped to landmark ids, other robots'
    sightings dropped, lines sorted by time, t = 0 at the later of the first command and
    the first true pose. Raises ReplayInputError (a ValueError) naming the file and line."""
    return _slamlab._mrclam_load(str(dataset_dir), int(robot))
