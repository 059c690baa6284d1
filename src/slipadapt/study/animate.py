"""``slipadapt animate`` (issue 16): simulate an episode or a lifetime with its trajectories and draw it.

The episodes are run again with their trajectories recorded
(:func:`~slipadapt.simulation.episode.run_episode`), at the α and k the
lifetime's log gives for each, and drawn by :mod:`~slipadapt.study.animation`.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError
from ..model.grid import Grid
from ..model.integrators import EXACT
from ..model.interpretation import Interpretation
from ..model.params import SLIPParams
from ..results.study_dir import FIG5_ANIMATIONS
from .animation import Clip, check_output, foot_positions, render


def _static(params: SLIPParams) -> bool:
    env = params.environment
    return not env.per_episode and env.change_after is None and env.wear == 0.0 and env.load_after is None


def _ground_of(params: SLIPParams):
    """h(x) of the ground the episodes meet, as a function of an array of x (m)."""
    from ..simulation.world import ground_heights

    return lambda x: ground_heights(params, x)


def _clip(alpha, k, params, integrator, ground, label=""):
    from ..simulation.episode import run_episode

    res = run_episode(alpha, k, params, integrator, trajectory=True)
    fx, fy = foot_positions(res.trajectory, alpha, params.rest_length, params.gravity, integrator == EXACT,
                            ground if not params.environment.ground.is_flat else None)
    return res, Clip(res.trajectory, alpha, k, params.rest_length, fx, fy, label)


def lifetime_clips(life, params: SLIPParams, integrator: str, ground=None):
    """A lifetime's episodes as clips (each run again with its trajectory, at the α and k of its log), the
    distance map D(α, k) of the paper's grid for the inset, and the path (α, k per episode)."""
    from ..simulation.engine import FirstEpisodes

    ground = _ground_of(params) if ground is None else ground
    a, k, d = life.column("alpha_deg"), life.column("stiffness"), life.column("distance")
    clips = []
    for i in range(life.episodes):
        res, clip = _clip(float(a[i]), float(k[i]), params, integrator, ground)
        label = (f"episode {i + 1}/{life.episodes}: α = {a[i]:.2f}°, k = {k[i]:.0f} N/m, D = {d[i]:.2f} m, "
                 f"{'stable' if res.stable else 'fell'}")
        clips.append(Clip(clip.trajectory, clip.alpha_deg, clip.stiffness, clip.rest_length, clip.foot_x,
                          clip.foot_y, label))
    grid = Grid()
    first = FirstEpisodes.run(grid, params, integrator)
    return clips, (grid.alpha_deg, grid.stiffness, first.baseline().distance), (a, k)


FIG5_FPS = 8.0


def fig5_animations(out_dir: Path, f5, params: SLIPParams, integrator: str) -> dict[str, str]:
    """GIFs of Fig. 5's two lifetimes (§3.2) in ``out_dir``, at :data:`FIG5_FPS` frames per second and real
    time, sped up to at most a minute each; returns the files written, by panel."""
    written = {}
    for tag, life in (("a", f5.successful), ("b", f5.unsuccessful)):
        if life is None:
            continue
        clips, landscape, points = lifetime_clips(life, params, integrator)
        render(clips, Path(out_dir) / FIG5_ANIMATIONS[tag], FIG5_FPS, 1.0, None, landscape, points)
        written[tag] = FIG5_ANIMATIONS[tag]
    return written


def animate(out: Path, alpha_deg: float, stiffness: float, params: SLIPParams, integrator: str,
            learner: dict | None = None, interpretation: Interpretation | None = None, fps: float = 25.0,
            speed: float = 1.0, progress: bool = False) -> dict:
    """Animate one episode from (α, k), or, with ``learner`` (the keyword arguments of
    :func:`~slipadapt.simulation.lifetime.run_lifetime` that pick a learner), its lifetime, into ``out``.

    Returns the frame count, the real-time factor used, the video's length (s) and the episodes drawn.
    """
    check_output(out, fps)
    ground = _ground_of(params)
    if learner is None:
        res, clip = _clip(alpha_deg, stiffness, params, integrator, ground)
        clips, landscape, points, episodes = [clip], None, None, 1
        outcome = "stable" if res.stable else "fell"
    else:
        from ..simulation.lifetime import run_lifetime

        if not _static(params):
            raise InputError("a lifetime is animated on one ground for every episode; leave out "
                             "--ground-per-episode, --ground-change-after, --wear and --load-after")
        interp = Interpretation() if interpretation is None else interpretation
        life = run_lifetime(alpha_deg, stiffness, interpretation=interp, params=params, integrator=integrator,
                            **learner)
        clips, landscape, points = lifetime_clips(life, params, integrator, ground)
        episodes, outcome = life.episodes, life.end.label
    infos, used = render(clips, Path(out), fps, speed, ground, landscape, points, progress)
    return {"out": str(out), "frames": len(infos), "fps": fps, "speed": used,
            "video_seconds": len(infos) / fps, "episodes": episodes, "outcome": outcome,
            "simulated_seconds": float(sum(c.trajectory[-1, 0] for c in clips))}
