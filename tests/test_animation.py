"""simulate --animate: a GIF with the frames asked for, and clear refusals before the run."""

import subprocess
import sys

import pytest
from PIL import Image

from granucoh import api
from granucoh.outputs.animation import check_target


def test_gif_has_the_frames(tmp_path):
    out = api.simulate(scene="wall", law="sjkr", bond=500, v0=0.2, animate=str(tmp_path / "a.gif"),
                       frames=4)
    assert out["animation"]["frames"] == 4 and out["animation"]["writer"] == "pillow"
    with Image.open(tmp_path / "a.gif") as im:
        assert im.n_frames == 4 and im.size[0] > 2 * im.size[1]
        first = im.convert("RGB").tobytes()
        im.seek(3)
        assert im.convert("RGB").tobytes() != first  # the picture moves


def test_impulsive_scene_too(tmp_path):
    out = api.simulate(scene="impulsive", law="jkr", bond=500, v0=0.01, theta_deg=90.0,
                       animate=str(tmp_path / "b.gif"), frames=3)
    assert out["animation"]["frames"] == 3


def test_refusals(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match=r"\.gif or \.mp4"):
        check_target(tmp_path / "a.avi")
    monkeypatch.setattr("shutil.which", lambda name: None)
    with pytest.raises(ValueError, match="ffmpeg"):
        check_target(tmp_path / "a.mp4")


def test_cli_refuses_before_the_run(tmp_path):
    done = subprocess.run([sys.executable, "-m", "granucoh", "simulate", "--law", "sjkr",
                           "--bond", "500", "--v0", "0.2", "--out", str(tmp_path / "r.csv"),
                           "--animate", str(tmp_path / "a.webm")], capture_output=True, text=True)
    assert done.returncode == 2 and ".gif or .mp4" in done.stderr
    assert not (tmp_path / "r.csv").exists()  # refused before anything was computed
