"""slamlab.render writes what `slamlab run` writes: the same result files, the figures and the
report, frames at the asked interval; bad options are refused before anything is written."""

import json

import pytest

from conftest import MRCLAM_CUT, SCENARIOS, cli, without_runtime

import slamlab


@pytest.fixture(scope="module")
def loc():
    return slamlab.run(slamlab.Scenario.from_file(str(SCENARIOS / "seed-localization.json")))


def test_render_writes_the_run_folder(tmp_path, loc):
    out = tmp_path / "out"
    slamlab.render(loc, str(out), every=150)
    cli("run", SCENARIOS / "seed-localization.json", "--out", tmp_path / "cli", "--every", 150,
        "--progress", "never")
    cli_files = sorted(p.relative_to(tmp_path / "cli") for p in (tmp_path / "cli").rglob("*"))
    py_files = sorted(p.relative_to(out) for p in out.rglob("*"))
    assert py_files == cli_files
    assert any(p.parts[0] == "frames" and p.suffix == ".png" for p in py_files)
    assert (out / "report.html").stat().st_size > 10000
    for name in ("trajectory.csv", "landmarks.csv"):
        assert (out / name).read_text() == (tmp_path / "cli" / name).read_text()
    assert without_runtime(json.loads((out / "metrics.json").read_text())) == \
        without_runtime(json.loads((tmp_path / "cli" / "metrics.json").read_text()))
    # Drawn again into the same folder: replaced whole.
    slamlab.render(loc, str(out), frames=False)
    assert not (out / "frames").exists() and (out / "report.html").exists()


def test_render_refuses_bad_options(tmp_path, loc):
    out = tmp_path / "never"
    for kwargs, message in [({"every": -1}, "^every: "), ({"jobs": 0}, "^jobs: "),
                            ({"camera": "orbit"}, "^camera: "),
                            ({"progress": "loud"}, "^progress: ")]:
        with pytest.raises(ValueError, match=message):
            slamlab.render(loc, str(out), **kwargs)
    assert not out.exists()
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(ValueError, match="it is a file, not a folder"):
        slamlab.render(loc, str(blocker))


def test_render_replay(tmp_path):
    r = slamlab.replay(slamlab.mrclam.load(str(MRCLAM_CUT), 3), mode="localization")
    out = tmp_path / "out"
    slamlab.render(r, str(out), frames=False)
    cli("replay", "mrclam", MRCLAM_CUT, "--robot", 3, "--mode", "localization", "--out",
        tmp_path / "cli", "--no-frames", "--progress", "never")
    assert sorted(p.name for p in out.iterdir()) == sorted(p.name for p in (tmp_path / "cli").iterdir())
    assert (out / "trajectory.csv").read_text() == (tmp_path / "cli" / "trajectory.csv").read_text()
