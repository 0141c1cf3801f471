from ._slamlab import Recording

def load(dataset_dir: str, robot: int) -> Recording:
    """Reads robot ``robot`` (1-5) of an MRCLAM dataset folder, as ``slamlab replay mrclam``
    does. Raises ReplayInputError (a ValueError) naming the file and line."""
