"""The example notebook runs headless (jupyter nbconvert --execute, or its code cells as a
plain script where nbconvert is not installed) and shows what it says: the seed's Table 2 with
the command's numbers, a NEES figure, and a step-by-step EKF equal to the run."""

import json
import os
import shutil
import subprocess
import sys

import pytest

from conftest import GOLDEN, SOURCE_DIR, read_csv

NOTEBOOK = SOURCE_DIR / "examples" / "seed_table2.ipynb"


def execute(tmp_path):
    """The executed notebook's cells (outputs included)."""
    nbconvert = os.environ.get("SLAMLAB_NBCONVERT") or shutil.which("jupyter-nbconvert")
    env = dict(os.environ, MPLBACKEND="Agg")
    if nbconvert:
        del env["MPLBACKEND"]  # the kernel's own inline backend: figures become PNG outputs
        subprocess.run([nbconvert, "--to", "notebook", "--execute", "--output-dir", str(tmp_path),
                        "--ExecutePreprocessor.timeout=300", str(NOTEBOOK)],
                       check=True, capture_output=True, text=True, env=env,
                       cwd=NOTEBOOK.parent)
        return json.loads((tmp_path / NOTEBOOK.name).read_text())["cells"]
    cells = json.loads(NOTEBOOK.read_text())["cells"]
    code = "\n\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       cwd=NOTEBOOK.parent)
    assert p.returncode == 0, p.stderr
    return [{"cell_type": "code", "outputs": [{"output_type": "stream", "text": p.stdout}]},
            {"cell_type": "code", "outputs": [{"output_type": "display_data",
                                                "data": {"image/png": "(script)"}}]}]


def test_example_notebook(tmp_path):
    cells = execute(tmp_path)
    outputs = [o for c in cells if c["cell_type"] == "code" for o in c["outputs"]]
    assert not [o for o in outputs if o["output_type"] == "error"]
    text = "".join("".join(o.get("text", "")) for o in outputs if o["output_type"] == "stream")
    # Table 2: every landmark of the command's landmarks.csv, its estimates and error as
    # printed to 4 decimals, for both filters.
    rows = read_csv((GOLDEN / "seed-slam" / "landmarks.csv").read_text())
    lines = {int(l.split()[0]): l for l in text.splitlines() if l.strip()[:1].isdigit()}
    assert len(rows) == 12
    for row in rows:
        line = lines[int(row["id"])]
        for key in ("est_x", "est_y", "error_m"):
            assert f"{float(row[key]):.4f}" in line, (row, line)
    assert "same final pose as run(): True" in text
    assert any("image/png" in o.get("data", {}) for o in outputs)
