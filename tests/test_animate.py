"""Issue 16's animations: frames read back from the GIF and MP4 files show the body where the trajectory
puts it, at the times the frame rate and real-time factor give; bad options are refused."""

import math

import numpy as np
import pytest
from test_cli import run

from slipadapt.model.params import SLIPParams
from slipadapt.simulation.episode import run_episode
from slipadapt.study.animation import MAX_VIDEO_SECONDS, Clip, find_body, foot_positions, read_frames, render, schedule

P = SLIPParams()


def _clip(alpha, k, integrator="euler", label=""):
    res = run_episode(alpha, k, P, integrator, trajectory=True)
    fx, fy = foot_positions(res.trajectory, alpha, P.rest_length, P.gravity, integrator == "exact")
    return res, Clip(res.trajectory, alpha, k, P.rest_length, fx, fy, label)


@pytest.mark.parametrize("suffix, integrator, tolerance", [(".gif", "euler", 1.5), (".mp4", "exact", 2.5)])
def test_frames_show_the_body_where_the_trajectory_is(tmp_path, suffix, integrator, tolerance):
    res, clip = _clip(68.0, 20000.0, integrator)
    out = tmp_path / f"episode{suffix}"
    infos, speed = render([clip], out, fps=8.0, speed=2.0)
    assert speed == 2.0
    frames = read_frames(out)
    assert len(frames) == len(infos) == math.floor(10.0 * 8 / 2) + 1
    traj = res.trajectory
    for info in infos[::5]:
        # the state shown is the trajectory's at t = j·speed/fps
        row = int(np.argmin(np.abs(traj[:, 0] - info.index * speed / 8.0)))
        assert (info.x, info.y) == (traj[row, 1], traj[row, 2])
        found = find_body(frames[info.index])
        assert found is not None
        col, line = info.body_pixel()
        assert abs(found[0] - col) <= tolerance and abs(found[1] - line) <= tolerance, (info, found)


def test_a_fall_ends_its_clip_and_the_view_follows_the_body(tmp_path):
    res, clip = _clip(40.0, 20000.0)
    assert not res.stable
    infos, _ = render([clip], tmp_path / "fall.gif", fps=20.0, speed=1.0)
    assert len(infos) == math.floor(res.duration * 20 + 1e-9) + 1
    assert all(i.view[0] <= i.x <= i.view[1] for i in infos)


def test_long_lifetimes_are_sped_up_to_a_minute():
    _, clip = _clip(68.0, 20000.0)
    frames, speed = schedule([clip] * 100, fps=25.0, speed=1.0)
    assert speed == pytest.approx(100 * 10.0 / MAX_VIDEO_SECONDS)
    assert len(frames) / 25.0 <= MAX_VIDEO_SECONDS + 100 / 25.0
    assert [f[0] for f in frames] == sorted(f[0] for f in frames)


def test_animate_a_lifetime_from_the_command_line(tmp_path):
    out = tmp_path / "life.gif"
    r = run("animate", "--alpha", "30", "--stiffness", "20000", "--angle-rule", "Increase, Unfixed, Fixed, 0.67, 0.23",
            "--out", str(out), "--fps", "4", "--playback-speed", "4", "--json")
    assert r.returncode == 0, r.stderr
    import json

    d = json.loads(r.stdout)
    life = json.loads(run("lifetime", "--alpha", "30", "--stiffness", "20000", "--angle-rule",
                          "Increase, Unfixed, Fixed, 0.67, 0.23", "--json").stdout)
    assert d["episodes"] == life["episodes"] and d["outcome"] == life["outcome"]
    assert len(read_frames(out)) == d["frames"]


@pytest.mark.parametrize("args, message", [
    (["--out", "OUT.avi"], ".gif or .mp4"),
    (["--out", "OUT.gif", "--fps", "0"], "--fps"),
    (["--out", "OUT.gif", "--fps", "-3"], "--fps"),
    # found by the slow fuzz: a GIF's frame lasts at most 655.35 s, and ffmpeg wrote a broken MP4 below 0.01 fps
    (["--out", "OUT.gif", "--fps", "1e-6"], "--fps"),
    (["--out", "OUT.mp4", "--fps", "0.009"], "--fps"),
    (["--out", "OUT.gif", "--playback-speed", "0"], "--playback-speed"),
    (["--out", "OUT.gif", "--angle-rule", "Increase, Unfixed, Fixed, 0.67, 0.23", "--wear", "0.01"],
     "one ground for every episode"),
    (["--out", "OUT.gif", "--integrator", "exact", "--ground", "step", "--step-x", "2", "--step-height", "0.05"],
     "does not record trajectories"),
])
def test_bad_options_give_one_line_and_write_nothing(tmp_path, args, message):
    args = [str(tmp_path / a.replace("OUT", "video")) if a.startswith("OUT") else a for a in args]
    r = run("animate", "--alpha", "68", "--stiffness", "20000", *args)
    assert r.returncode == 2 and message in r.stderr and r.stderr.count("\n") == 1, r.stderr
    assert not any(tmp_path.iterdir())


def test_an_unwritable_out_is_refused(tmp_path):
    locked = tmp_path / "ro"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        r = run("animate", "--alpha", "68", "--stiffness", "20000", "--out", str(locked / "v.gif"), "--fps", "2")
        if r.returncode == 0:
            pytest.skip("running as a user who may write anywhere")
        assert r.returncode == 2 and r.stderr.count("\n") == 1 and "Traceback" not in r.stderr
        assert not any(locked.iterdir())
    finally:
        locked.chmod(0o700)
