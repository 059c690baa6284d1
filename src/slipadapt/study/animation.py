"""Animations of the SLIP hopping and learning (issue 16): frames drawn from recorded trajectories.

An animation is a list of :class:`Clip` (one episode each, its trajectory and
labels) played one after another. Frame j of a clip shows the state at
t_j = j·speed/fps seconds into the episode (the trajectory row nearest t_j),
so ``speed`` is the real-time factor. If the whole animation would last
longer than :data:`MAX_VIDEO_SECONDS` of video, the speed is raised until it
does not. Each frame draws the ground, the body (a red disc), its trail,
the leg as a spring from the foot to the body, a clock, the phase, and for
lifetimes the episode's index, α, k, D and outcome with an inset of the
learner's path over the distance map D(α, k). Reads recorded results only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..model import limits
from ..model.status import PHASE_STANCE

MAX_VIDEO_SECONDS = 60.0
"""Longest video, s: a 100-episode lifetime is sped up to fit."""
FORMATS = (".gif", ".mp4")
"""The file types ``animate`` writes: GIF through Pillow, MP4 (H.264) through imageio-ffmpeg's own ffmpeg."""
SIZE = (640, 360)
"""Frame size, pixels."""
WINDOW = 5.6
"""Width of the view, m; it moves on in steps of half a window as the body runs. With the axes' shape
this makes the view 2.8 m high, with one metre as long across as up."""
BODY_RGB = (255, 0, 0)
"""The body's colour, which nothing else in a frame uses (the tests find the body by it)."""
AXES_BOX = (0.07, 0.12, 0.9, 0.8)
"""The main axes in figure coordinates (left, bottom, width, height)."""
_T, _X, _Y, _VX, _VY, _PHASE = range(6)
_ASPECT = (AXES_BOX[3] * SIZE[1]) / (AXES_BOX[2] * SIZE[0])


@dataclass(frozen=True)
class Clip:
    """One episode to play: its trajectory rows (t, x, y, vx, vy, phase) and what labels it.

    ``foot_x`` and ``foot_y`` give the foot on the ground in each stance row
    (NaN in flight); ``label`` is the caption (empty for a single episode).
    """

    trajectory: np.ndarray
    alpha_deg: float
    stiffness: float
    rest_length: float
    foot_x: np.ndarray
    foot_y: np.ndarray
    label: str = ""


@dataclass(frozen=True)
class FrameInfo:
    """What frame ``index`` shows: clip, trajectory row, episode time (s), body (x, y) in m and the view."""

    index: int
    clip: int
    row: int
    time: float
    x: float
    y: float
    view: tuple[float, float, float, float]

    def body_pixel(self, size=SIZE) -> tuple[float, float]:
        """Where the body's centre falls in the frame, pixels from the top left (column, row)."""
        x0, x1, y0, y1 = self.view
        left, bottom, width, height = AXES_BOX
        col = (left + width * (self.x - x0) / (x1 - x0)) * size[0]
        row = (1.0 - (bottom + height * (self.y - y0) / (y1 - y0))) * size[1]
        return col, row


def check_output(path: Path, fps: float) -> Path:
    """Refuse an output file of another type than :data:`FORMATS` or a frame rate outside
    :data:`~slipadapt.model.limits.FPS`, before any work."""
    path = Path(path)
    if path.suffix.lower() not in FORMATS:
        raise InputError(f"--out must end in .gif or .mp4, got {path.name[-40:]!r}")
    limits.FPS.check(fps)
    return path


def schedule(clips: list[Clip], fps: float, speed: float,
             max_seconds: float = MAX_VIDEO_SECONDS) -> tuple[list[tuple[int, int, float]], float]:
    """The frames as (clip, row, episode time) and the real-time factor used (``speed`` or more, so the
    video lasts at most ``max_seconds``)."""
    total = sum(float(c.trajectory[-1, _T]) for c in clips)
    speed = max(speed, total / max_seconds) if total > 0 else speed
    frames = []
    for ci, clip in enumerate(clips):
        t = clip.trajectory[:, _T]
        n = int(math.floor(t[-1] * fps / speed + 1e-9)) + 1
        for j in range(n):
            tj = j * speed / fps
            row = int(np.clip(np.searchsorted(t, tj), 0, len(t) - 1))
            if row > 0 and abs(t[row - 1] - tj) <= abs(t[row] - tj):
                row -= 1
            frames.append((ci, row, tj))
    return frames, speed


def _spring(x0, y0, x1, y1, coils=6, width=0.05):
    """A zigzag from (x0, y0) to (x1, y1), m: straight ends, ``coils`` turns in the middle."""
    dx, dy = x1 - x0, y1 - y0
    length = math.hypot(dx, dy) or 1e-9
    ux, uy = dx / length, dy / length
    s = np.concatenate([[0.0, 0.15], np.linspace(0.2, 0.8, 2 * coils + 1), [0.85, 1.0]])
    offset = np.zeros_like(s)
    offset[2:-2] = width * np.where(np.arange(2 * coils + 1) % 2 == 0, 0.0, np.where(
        (np.arange(2 * coils + 1) // 2) % 2 == 0, 1.0, -1.0))
    return x0 + s * dx - offset * uy, y0 + s * dy + offset * ux


class _Painter:
    """One Matplotlib figure whose moving artists are drawn over a cached background, frame by frame, and
    read back as RGB arrays. The background (axes, ground, inset) is drawn again only when the view moves."""

    def __init__(self, clips, ground, landscape, path_points):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.clips, self.ground, self.landscape, self.path_points = clips, ground, landscape, path_points
        self.fig = Figure(figsize=(SIZE[0] / 100, SIZE[1] / 100), dpi=100)
        self.canvas = FigureCanvasAgg(self.fig)
        self.ax = self.fig.add_axes(AXES_BOX)
        self.ax.set_xlabel("x (m)", fontsize=8)
        self.ax.set_ylabel("y (m)", fontsize=8)
        self.ax.tick_params(labelsize=7)
        self.ground_line, = self.ax.plot([], [], color="#8b5a2b", lw=2)
        self.trail, = self.ax.plot([], [], color="0.7", lw=1, animated=True)
        self.leg, = self.ax.plot([], [], color="black", lw=1.2, animated=True)
        self.foot, = self.ax.plot([], [], "o", color="black", ms=3, animated=True)
        red = tuple(c / 255 for c in BODY_RGB)
        self.body, = self.ax.plot([], [], "o", color=red, mec=red, ms=12, antialiased=False, animated=True)
        self.clock = self.ax.text(0.01, 0.95, "", transform=self.ax.transAxes, fontsize=9, va="top",
                                  animated=True)
        self.caption = self.fig.text(0.07, 0.95, "", fontsize=8, va="center", animated=True)
        self.moving = [self.trail, self.leg, self.foot, self.body, self.clock, self.caption]
        if landscape is not None:
            alpha, stiffness, distance = landscape
            inset = self.fig.add_axes((0.72, 0.55, 0.24, 0.34))
            inset.pcolormesh(alpha, stiffness, distance.T, cmap="Greys", shading="nearest")
            inset.tick_params(labelsize=5)
            inset.set_xlabel("α (deg)", fontsize=5, labelpad=0)
            inset.set_ylabel("k (N/m)", fontsize=5, labelpad=0)
            inset.set_title("D(α, k) and the path", fontsize=6, pad=2)
            self.path_line, = inset.plot([], [], "-", color="tab:blue", lw=0.8, animated=True)
            self.path_now, = inset.plot([], [], "s", color="tab:blue", ms=4, animated=True)
            self.moving += [self.path_line, self.path_now]
        self.view = None
        self.background = None

    def _backdrop(self, view) -> None:
        self.ax.set_xlim(view[0], view[1])
        self.ax.set_ylim(view[2], view[3])
        gx = np.linspace(view[0], view[1], 200)
        self.ground_line.set_data(gx, self.ground(gx))
        self.canvas.draw()
        self.background = self.canvas.copy_from_bbox(self.fig.bbox)
        self.view = view

    def draw(self, clip_index: int, row: int, t: float) -> tuple[np.ndarray, tuple]:
        clip = self.clips[clip_index]
        tr = clip.trajectory
        x, y = float(tr[row, _X]), float(tr[row, _Y])
        x0 = WINDOW / 2 * math.floor((x - WINDOW / 4) / (WINDOW / 2))
        y_lo = min(-0.3, float(np.min(self.ground(np.linspace(x0, x0 + WINDOW, 200)))) - 0.3)
        view = (x0, x0 + WINDOW, y_lo, y_lo + WINDOW * _ASPECT)
        if view != self.view:
            self._backdrop(view)
        self.canvas.restore_region(self.background)
        first = max(0, row - 2000)
        self.trail.set_data(tr[first:row + 1, _X], tr[first:row + 1, _Y])
        if tr[row, _PHASE] == PHASE_STANCE and np.isfinite(clip.foot_x[row]):
            fx, fy = float(clip.foot_x[row]), float(clip.foot_y[row])
            phase = "stance"
        else:
            a = math.radians(clip.alpha_deg)
            fx, fy = x + clip.rest_length * math.cos(a), y - clip.rest_length * math.sin(a)
            phase = "flight"
        self.leg.set_data(*_spring(fx, fy, x, y))
        self.foot.set_data([fx], [fy])
        self.body.set_data([x], [y])
        self.clock.set_text(f"t = {t:5.2f} s   {phase}")
        self.caption.set_text(clip.label)
        if self.landscape is not None:
            a, k = self.path_points
            self.path_line.set_data(a[:clip_index + 1], k[:clip_index + 1])
            self.path_now.set_data(a[clip_index:clip_index + 1], k[clip_index:clip_index + 1])
        for artist in self.moving:
            self.fig.draw_artist(artist)
        rgb = np.asarray(self.canvas.buffer_rgba())[:, :, :3].copy()
        return rgb, view


def render(clips: list[Clip], path: Path, fps: float, speed: float, ground=None, landscape=None,
           path_points=None, progress: bool = False) -> tuple[list[FrameInfo], float]:
    """Draw ``clips`` into ``path`` (.gif or .mp4, written atomically); returns every frame's
    :class:`FrameInfo` and the real-time factor used.

    ``ground`` maps an array of x (m) to h(x) (m), default flat; ``landscape``
    (α grid, k grid, D map) and ``path_points`` (α and k per clip) draw the
    lifetime's inset.
    """
    from tqdm import tqdm

    from ..results.store import atomic_write

    path = check_output(path, fps)
    ground = ground or (lambda x: np.zeros_like(x))
    frames, speed = schedule(clips, fps, speed)
    painter = _Painter(clips, ground, landscape, path_points)
    infos: list[FrameInfo] = []
    bar = tqdm(total=len(frames), desc="frames", unit="frame", disable=None if progress else True)

    def pictures():
        for j, (ci, row, t) in enumerate(frames):
            rgb, view = painter.draw(ci, row, t)
            tr = clips[ci].trajectory
            infos.append(FrameInfo(j, ci, row, t, float(tr[row, _X]), float(tr[row, _Y]), view))
            bar.update(1)
            yield rgb

    try:
        if path.suffix.lower() == ".gif":
            atomic_write(path, lambda tmp: _write_gif(tmp, pictures(), fps))
        else:
            atomic_write(path, lambda tmp: _write_mp4(tmp, pictures(), fps))
    finally:
        bar.close()
    return infos, speed


def _write_gif(tmp: Path, pictures, fps: float) -> None:
    from PIL import Image

    images = [Image.fromarray(rgb).quantize(colors=128, method=Image.Quantize.MEDIANCUT) for rgb in pictures]
    images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps),
                   loop=0, optimize=False)


def _write_mp4(tmp: Path, pictures, fps: float) -> None:
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(str(tmp), SIZE, fps=fps, codec="libx264", pix_fmt_out="yuv420p",
                                         macro_block_size=8, output_params=["-f", "mp4"], quality=7)
    writer.send(None)
    try:
        for rgb in pictures:
            writer.send(np.ascontiguousarray(rgb))
    finally:
        writer.close()


def read_frames(path: Path) -> list[np.ndarray]:
    """The frames of a GIF or MP4 written by :func:`render`, as RGB arrays (for checks and tests)."""
    path = Path(path)
    if path.suffix.lower() == ".gif":
        from PIL import Image, ImageSequence

        with Image.open(path) as im:
            return [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]
    import imageio_ffmpeg

    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    w, h = meta["size"]
    return [np.frombuffer(f, np.uint8).reshape(h, w, 3) for f in reader]


def find_body(rgb: np.ndarray) -> tuple[float, float] | None:
    """The centre (column, row) of the body's red pixels in a frame, or None if there are none."""
    r, g, b = (rgb[:, :, i].astype(int) for i in range(3))
    mask = (r > 170) & (g < 90) & (b < 90)
    if mask.sum() < 5:
        return None
    rows, cols = np.nonzero(mask)
    return float(cols.mean()), float(rows.mean())


def foot_positions(trajectory: np.ndarray, alpha_deg: float, rest_length: float, gravity: float, exact: bool,
                   ground=None) -> tuple[np.ndarray, np.ndarray]:
    """The foot (x, y), m, of every stance row (NaN in flight).

    Euler puts the foot down at x + l0·cos α in the step that touches down
    (the first stance row). In continuous time the touchdown lies between
    rows; the foot is found from the flight parabola of the last flight row
    to the touchdown height. On a ground profile the foot stands on h(x).
    """
    a = math.radians(alpha_deg)
    phase = trajectory[:, _PHASE]
    fx = np.full(len(phase), np.nan)
    start = np.nonzero((phase == PHASE_STANCE) & (np.r_[0.0, phase[:-1]] != PHASE_STANCE))[0]
    for s in start:
        if exact and s > 0:
            x, y, vx, vy = trajectory[s - 1, _X:_PHASE]
            d = y - rest_length * math.sin(a)
            tau = (vy + math.sqrt(max(vy * vy + 2 * gravity * max(d, 0.0), 0.0))) / gravity
            foot = x + vx * tau + rest_length * math.cos(a)
        else:
            foot = trajectory[s, _X] + rest_length * math.cos(a)
        end = s
        while end < len(phase) and phase[end] == PHASE_STANCE:
            end += 1
        fx[s:end] = foot
    fy = np.where(np.isfinite(fx), 0.0, np.nan)
    if ground is not None and np.isfinite(fx).any():
        fy[np.isfinite(fx)] = ground(fx[np.isfinite(fx)])
    return fx, fy
