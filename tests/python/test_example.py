"""The example notebook runs headless (jupyter nbconvert --execute, or its code cells as a
plain script where nbconvert is not installed) and shows what it says: the seed's Table 2 with
the command's numbers, a NEES figure, and a step-by-step EKF equal to the run."""

import base64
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
    # No nbconvert: the code cells as one script, the figure the notebook shows saved as PNG.
    cells = json.loads(NOTEBOOK.read_text())["cells"]
    code = "\n\n".join("".join(c["source"]) for c in cells if c["cell_type"] == "code")
    png = tmp_path / "figure.png"
    code += ("\nimport matplotlib.pyplot as plt\nassert plt.get_fignums()\n"
             f"plt.figure(plt.get_fignums()[0]).savefig({str(png)!r})\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       cwd=NOTEBOOK.parent)
    assert p.returncode == 0, p.stderr
    data = png.read_bytes()
    assert data.startswith(b"\x89PNG")
    return [{"cell_type": "code", "outputs": [{"output_type": "stream", "text": p.stdout},
                                              {"output_type": "display_data",
                                               "data": {"image/png": base64.b64encode(data)}}]}]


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
    # The NEES figure: a real PNG of some size (two panels of curves and bands).
    pngs = [base64.b64decode(o["data"]["image/png"]) for o in outputs
            if "image/png" in o.get("data", {})]
    assert len(pngs) == 1
    assert pngs[0].startswith(b"\x89PNG") and len(pngs[0]) > 20000
