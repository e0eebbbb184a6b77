"""Every example runs as it is, with a short end time: the TOML scene files through the CLI,
the Python scripts with their own command-line flags."""

import pathlib
import runpy
import sys

import pytest

import shallowsph as ss
from shallowsph.cli import main

pytest.importorskip("xarray")
pytest.importorskip("matplotlib")

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"
PNG = b"\x89PNG\r\n\x1a\n"

#: Short runs of the scripts, each with its own flags; output goes to a temporary folder.
SCRIPTS = {
    "gauges_and_output.py": ["--until", "1.0"],
    "surface_2d.py": ["--until", "0.3"],
    "sweep_layer_width.py": ["--quick"],
    # The docs' study scripts, coarse: a few minutes, writing into the temporary folder.
    "absorbing_study.py": ["--quick"],
    "tradeoffs.py": ["--quick"],
    "coast_validation.py": ["--quick"],
    "wave_tank.py": ["--quick"],
}
NOT_RUN_HERE = set()


def test_every_script_is_covered():
    scripts = {p.name for p in EXAMPLES.glob("*.py")}
    assert scripts - NOT_RUN_HERE == set(SCRIPTS)


@pytest.mark.parametrize("path", sorted(EXAMPLES.glob("*.toml")), ids=lambda p: p.name)
def test_scene_file_runs(path, tmp_path, capsys):
    scene = ss.Scene.from_toml(path)
    until = "0.3" if scene.dim == 2 else "1.0"
    out, png = tmp_path / f"{path.stem}.nc", tmp_path / f"{path.stem}.png"
    assert main(["run", str(path), "--until", until, "--out", str(out), "--plot", str(png)]) == 0
    assert "steps" in capsys.readouterr().out
    assert out.stat().st_size > 0 and png.read_bytes()[:8] == PNG
    # Every example's scene survives a round trip through TOML.
    again = ss.Scene.from_toml(scene.to_toml())
    assert again.n_particles == scene.n_particles


@pytest.mark.parametrize("name", sorted(SCRIPTS))
def test_script_runs(name, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", [name, *SCRIPTS[name], "--outdir", str(tmp_path)])
    runpy.run_path(str(EXAMPLES / name), run_name="__main__")
    assert capsys.readouterr().out
    pngs = list(tmp_path.rglob("*.png"))
    assert pngs and all(p.read_bytes()[:8] == PNG for p in pngs)
