"""The command line: shallowsph run [SCENE.toml] [--until T] [--every DT] [--out F] [--plot F]."""

import os
import subprocess
import sys

import numpy as np
import pytest

import shallowsph as ss
from shallowsph.cli import main

xr = pytest.importorskip("xarray")
pytest.importorskip("matplotlib")

PNG = b"\x89PNG\r\n\x1a\n"

SCENE = """
[scene]
lo = [0.0]
hi = [20.0]
dx = 0.2
depth = 1.0

[scene.eta]
shape = "gaussian"
center = [10.0]
width = 1.0
amplitude = 0.01

[scene.boundaries]
"x+" = { width = 2.0 }

[run]
until = 1.0
every = 0.5
gauges = { points = [[5.0], [15.0]] }
"""


def test_version_and_help(capsys):
    with pytest.raises(SystemExit) as exit:
        main(["--version"])
    assert exit.value.code == 0
    assert capsys.readouterr().out.strip() == f"shallowsph {ss.__version__}"
    with pytest.raises(SystemExit) as exit:
        main(["--help"])
    assert exit.value.code == 0
    assert "run" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exit:
        main(["run", "--help"])
    out = capsys.readouterr().out
    assert exit.value.code == 0
    assert all(flag in out for flag in ("SCENE.toml", "--until", "--every", "--out", "--plot"))
    assert main([]) == 2


def test_default_scene_prints_the_summary_and_writes_the_file_and_figure(tmp_path, capsys):
    out, png = tmp_path / "default.nc", tmp_path / "default.png"
    assert main(["run", "--dx", "0.4", "--until", "14.8", "--out", str(out), "--plot", str(png)]) == 0
    text = capsys.readouterr().out
    for word in ("steps", "wall time", "reflection", "water budget", str(out), str(png)):
        assert word in text
    assert png.read_bytes()[:8] == PNG
    with xr.open_dataset(out) as ds:
        assert ds["run"].values.tolist() == ["wall", "layer", "infinity"]
        assert ds["time"].values.tolist() == pytest.approx([0.0, 7.4, 14.8])
        eta = ds["eta"]
        # All three start from the same pulse; by 14.8 s the right half has reached x = 100:
        # the wall sends it back, the layer lets it out almost as infinity does.
        assert np.allclose(eta.sel(run="wall")[0], eta.sel(run="layer")[0], rtol=0, atol=1e-6)
        assert float(eta.sel(run="wall")[0].max()) > 0.009
        late = eta.isel(time=-1)
        reflected_wall = float(np.max(np.abs(late.sel(run="wall") - late.sel(run="infinity"))))
        reflected_layer = float(np.max(np.abs(late.sel(run="layer") - late.sel(run="infinity"))))
        assert reflected_layer < reflected_wall
        assert ds.attrs["reflection"] >= 0 and "scene" in ds.attrs


def test_scene_file_run(tmp_path, capsys, monkeypatch):
    scene = tmp_path / "tiny.toml"
    scene.write_text(SCENE)
    monkeypatch.chdir(tmp_path)  # default outputs: tiny.nc and tiny.png here
    assert main(["run", "tiny.toml", "--no-progress"]) == 0
    text = capsys.readouterr().out
    assert "steps" in text and "water budget" in text and "gauges" in text
    assert (tmp_path / "tiny.png").read_bytes()[:8] == PNG
    with xr.open_dataset(tmp_path / "tiny.nc") as ds:
        assert ds["time"].values.tolist() == [0.0, 0.5, 1.0]
        assert ds.sizes["gauge"] == 2
        assert ds.attrs["scene_format"] == "toml"


def test_flags_override_the_file(tmp_path, capsys):
    scene = tmp_path / "tiny.toml"
    scene.write_text(SCENE)
    out = tmp_path / "other.nc"
    assert main(["run", str(scene), "--until", "0.4", "--every", "0.2", "--out", str(out),
                 "--plot", ""]) == 0
    with xr.open_dataset(out) as ds:
        assert ds["time"].values == pytest.approx([0.0, 0.2, 0.4])
    assert not (tmp_path / "tiny.png").exists()
    assert "figure" not in capsys.readouterr().out


def test_reflection_flag(tmp_path, capsys):
    scene = tmp_path / "tiny.toml"
    scene.write_text(SCENE)
    assert main(["run", str(scene), "--until", "4", "--out", "", "--plot", "", "--reflection"]) == 0
    assert "R_A" in capsys.readouterr().out


def test_errors_go_to_stderr_with_the_key(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text(SCENE.replace("dx = 0.2", "dx = 0.2\ncolour = 'blue'"))
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.toml" in err and "colour" in err and "allowed" in err
    no_until = tmp_path / "no_until.toml"
    no_until.write_text(SCENE.replace("until = 1.0\n", ""))
    assert main(["run", str(no_until)]) == 2
    assert "--until" in capsys.readouterr().err
    assert main(["run", str(tmp_path / "missing.toml")]) == 2
    assert "missing.toml" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["run", "--until", "-1"])


def test_check(tmp_path, capsys):
    scene = tmp_path / "tiny.toml"
    scene.write_text(SCENE)
    assert main(["check", str(scene)]) == 0
    assert "ok" in capsys.readouterr().out


def test_console_script_prints_no_progress_bar_in_ci(tmp_path):
    """CI=true and no terminal: stdout has the summary, stderr stays empty."""
    scene = tmp_path / "tiny.toml"
    scene.write_text(SCENE)
    env = dict(os.environ, CI="true")
    env.pop("SHALLOWSPH_PROGRESS", None)
    done = subprocess.run([sys.executable, "-m", "shallowsph", "run", str(scene), "--out",
                           str(tmp_path / "t.nc"), "--plot", ""], env=env, capture_output=True,
                          text=True, timeout=120, stdin=subprocess.DEVNULL)
    assert done.returncode == 0, done.stderr
    assert "steps" in done.stdout
    assert done.stderr == ""
