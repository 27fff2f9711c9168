"""``plan --animate``: animation.gif shows own hull and every vessel moving in time, frames
at the instants the module says, a progress bar while it renders; nothing without the flag."""

from __future__ import annotations

import numpy as np
from PIL import Image

from asvtraj.output import animation

from .conftest import SCENARIOS


def test_animate_writes_a_gif_of_the_vessels_moving(tmp_path, cli, monkeypatch) -> None:
    monkeypatch.setattr(animation, "FRAMES", 12)  # the property, not the length, is tested
    result = cli("plan", SCENARIOS / "traffic.yaml", "--objective", "min_control",
                 "--animate", "--out", tmp_path)
    assert result.exit_code == 0, result.output
    assert "animation.gif [##############################] 12/12 frames" in result.stderr
    gif = tmp_path / "traffic" / "min_control" / "animation.gif"
    with Image.open(gif) as im:
        assert im.n_frames == 12
        frames = []
        for k in (2, 6, 11):
            im.seek(k)
            frames.append(np.asarray(im.convert("RGB"), dtype=int))
    # Own hull (navy, give or take the GIF palette) is elsewhere in each frame: it moves.
    navy = np.array([0x08, 0x30, 0x6B])
    where = [np.argwhere(np.abs(f - navy).sum(axis=2) < 60).mean(axis=0) for f in frames]
    assert np.linalg.norm(where[0] - where[1]) > 20 and np.linalg.norm(where[1] - where[2]) > 20
    assert frames[0].shape == frames[2].shape and np.abs(frames[0] - frames[2]).sum() > 0
    result = cli("plan", SCENARIOS / "traffic.yaml", "--objective", "min_control", "--out",
                 tmp_path / "plain")
    assert not (tmp_path / "plain" / "traffic" / "min_control" / "animation.gif").exists()


def test_frame_times_span_the_plan() -> None:
    t = animation.frame_times(72.6)
    assert t[0] == 0.0 and t[-1] == 72.6 and len(t) == animation.FRAMES
    assert len(animation.frame_times(1.0)) == 5  # a frame every MIN_STEP_S on a short plan
