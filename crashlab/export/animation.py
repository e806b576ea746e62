"""Animation of a run: its scene (crashlab.export.scene) drawn frame by frame and encoded.

Frames are the axes, curves and labels drawn once by matplotlib (Agg) and, on a copy of that
picture, the moving parts (vehicles, seat, occupant, time cursors) drawn with Pillow. They are
encoded as H.264 MP4 by the ffmpeg that the ``imageio-ffmpeg`` package ships; without it, an
animated GIF (Pillow) of half the size. Time runs ``output.animation_frame_step`` of simulated
time per frame at :data:`FPS` frames per second.

For the MP4 the moving parts are drawn straight into YCbCr (BT.601, the limited "TV" range that
ffmpeg's RGB to yuv420p conversion gives): the picture's colours are converted once and each
ink colour once, and since the conversion is affine, Pillow's alpha blending and antialiased
text in YCbCr are the blend and text in RGB, converted. Each frame then goes to ffmpeg as
yuv420p planes, so ffmpeg only encodes (its colour conversion of every RGB frame was about
0.5 s of CPU for a run's 201 frames, more than x264's own work): the picture's planes, with
the regions the frame changes (the vehicles' and the cabin's panels, the cursors, the time;
under half the frame) split into Y and 2 x 2 averaged Cb and Cr by Pillow.

Pillow's inks, fonts and panels: crashlab.export.pixels.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from crashlab.errors import ExportError
from crashlab.export.pixels import (
    Glyphs,
    Ink,
    Panel,
    dotted,
    rgba,
    to_ycbcr,
    ycbcra,
)
from crashlab.export.pixels import font as _font
from crashlab.export.scene import (  # noqa: F401 - re-exported: the animation's scene
    AIRBAG_DEPTH,
    BACKREST_DEPTH,
    COLOURS,
    CUSHION_DEPTH,
    DEFAULT_FRAME_STEP,
    Pad,
    RigidMotion,
    Scene,
    cabin_limits,
    design_geometry,
    draw_cabin,
    run_scene,
)
from crashlab.runtime.atomic import atomic_path

FPS = 25  # frames per second of the video
MP4_FILE = "animation.mp4"
GIF_FILE = "animation.gif"
SIZE = (1280, 720)  # [px] of a single run's video (and of a pair's)
DPI = 100
# A title's height in axes units, given: matplotlib then skips placing it automatically, which
# lays out each titled axes' y ticks once more (a quarter of the figures' time) only to lift the
# title over top tick labels (none here) or over a y offset text ("1e5", top left) it would
# overlap (the figures' titles too: crashlab.export.plots)
TITLE_Y = 1.0
G = 9.80665


# --------------------------------------------------------------------------------------------
# rendering
# --------------------------------------------------------------------------------------------
_SIGNALS = (
    # (column, label, unit label, scale)
    ("head_acceleration_resultant", "head acceleration, resultant", "m/s²", 1.0),
    ("sensor_acceleration_x", "sensor acceleration x", "m/s²", 1.0),
    ("contact_head_headrest", "head–headrest force", "N", 1.0),
)
_LINE_STYLES = ("-", "--")
_STRIP = 6  # [px] a cursor's marker radius and line width, and one more: its region's half width


class Animator:
    """Frames of one or more scenes side by side.

    The axes, curves and labels are drawn once by matplotlib; each frame draws the moving parts
    (vehicles, seat, occupant, time cursors) with Pillow on copies of that picture's regions,
    about ten times faster than redrawing matplotlib artists (measured: 3-4 ms against 35 ms a
    frame at 1280 x 720).
    """

    def __init__(
        self,
        scenes: Sequence[Scene],
        size: tuple[int, int] = SIZE,
        title: str = "",
        ycbcr: bool = False,
    ) -> None:
        # matplotlib (~0.35 s to import) only where frames are drawn: the page module imports
        # this one for its constants
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from PIL import Image

        self.scenes = list(scenes)
        n = len(self.scenes)
        self.fig = Figure(figsize=(size[0] / DPI, size[1] / DPI), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        fig = self.fig
        grid = fig.add_gridspec(
            3, n + 1, width_ratios=[1.0] * n + [0.9 if n == 1 else 0.8],
            height_ratios=[1, 1, 1], left=0.05, right=0.985, bottom=0.08, top=0.9,
            wspace=0.28, hspace=0.45,
        )  # fmt: skip
        fig.text(0.01, 0.955, title, ha="left", va="center", fontsize=11)
        self.vehicle_axes, self.cabin_axes = [], []
        for k, scene in enumerate(self.scenes):
            top = fig.add_subplot(grid[0, k])
            cabin = fig.add_subplot(grid[1:, k])
            self._vehicles_axes(top, scene, label=scene.label if n > 1 else "")
            self._cabin_axes(cabin, scene)
            self.vehicle_axes.append(top)
            self.cabin_axes.append(cabin)
        self.plot_axes = [fig.add_subplot(grid[r, n]) for r in range(3)]
        self.markers: list[list[tuple[Scene, str]]] = []
        for ax, spec in zip(self.plot_axes, _SIGNALS, strict=True):
            self.markers.append(self._signal_axes(ax, *spec))
        self.plot_axes[-1].set_xlabel("time [ms]")
        self.canvas.draw()
        width, height = self.canvas.get_width_height()
        self.size = (width, height)
        picture = np.asarray(self.canvas.buffer_rgba())[..., :3]
        # ycbcr: frames (and inks) in YCbCr, for the MP4's yuv420p (see the module's docstring)
        self.ink: Ink = ycbcra if ycbcr else rgba
        self.background = Image.fromarray(to_ycbcr(picture) if ycbcr else picture.copy(), "RGB")
        self.panels = {id(ax): Panel(ax, height, self.background) for ax in fig.axes}
        self.fonts = {
            "time": Glyphs(_font(20, weight="bold")),
            "small": Glyphs(_font(11)),
            "mono": Glyphs(_font(11, family="DejaVu Sans Mono")),
            "label": Glyphs(_font(12, weight="bold")),
        }
        self._regions()
        half = self.background.reduce(2)  # (odd sizes: the video pads them)
        self._planes = (np.asarray(self.background.getchannel(0)),
                        np.asarray(half.getchannel(1)), np.asarray(half.getchannel(2)))  # fmt: skip

    # ---- static panels (matplotlib) ----------------------------------------------------------
    def _vehicles_axes(self, ax: Any, scene: Scene, label: str) -> None:
        """Both vehicles, seen from the side, in a window that follows vehicle 1."""
        ax.set_aspect("equal", adjustable="box")
        v = scene.vehicle
        span = v.front_bumper[0] - v.rear_bumper[0]
        # centred half a car from vehicle 1 toward the striker, so both are in view
        centre = -0.5 * span * scene.drawing.headings.get("vehicle_2", 1.0)
        ax.set_xlim(centre - 1.35 * span, centre + 1.35 * span)
        ax.set_ylim(-0.2, 1.8)
        ax.set_xlabel("x − x₁(t) [m]  (the window follows vehicle 1)", fontsize=8)
        ax.set_ylabel("z [m]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.axhline(0.0, color="0.3", lw=1.0)
        ax.set_title(label or "vehicles", fontsize=10, y=TITLE_Y)

    def _cabin_axes(self, ax: Any, scene: Scene) -> None:
        """Seat, interior and occupant in the vehicle-1 frame, to scale."""
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlabel("x [m] (vehicle 1 frame, forward →)", fontsize=8)
        ax.set_ylabel("z [m]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.2)
        x_lo, x_hi, z_lo, z_hi = cabin_limits(scene)
        ax.set_xlim(x_lo, x_hi)
        ax.set_ylim(z_lo, z_hi)

    def _signal_axes(
        self, ax: Any, column: str, label: str, unit: str, scale: float
    ) -> list[tuple[Scene, str]]:
        ax.set_title(label, fontsize=9, y=TITLE_Y)
        ax.set_ylabel(f"[{unit}]", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(True, alpha=0.3)
        t_end = max(float(s.times[-1]) for s in self.scenes) * 1e3
        ax.set_xlim(0.0, t_end)
        markers = []
        for k, scene in enumerate(self.scenes):
            h = scene.histories
            if column not in h.columns:
                continue
            colour = f"C{k}"
            ax.plot(h["time"] * 1e3, h[column] * scale, _LINE_STYLES[k % 2], color=colour,
                    lw=1.1, label=scene.label)  # fmt: skip
            if scene.trigger_time is not None:
                ax.axvline(scene.trigger_time * 1e3, color=colour, ls=":", lw=1.0)
                if column.startswith("sensor"):
                    ax.annotate(f"trigger {scene.trigger_time * 1e3:.1f} ms",
                                (scene.trigger_time * 1e3, 0.9 - 0.13 * k),
                                xycoords=("data", "axes fraction"), fontsize=7, color=colour,
                                xytext=(3, 0), textcoords="offset points")  # fmt: skip
            markers.append((scene, colour))
        if column.startswith("sensor"):
            threshold = self.scenes[0].threshold
            if threshold is not None:
                ax.axhline(float(threshold), color="0.3", ls="--", lw=0.9)
                ax.annotate(f"threshold {float(threshold):g} m/s²", (0.99, float(threshold)),
                            xycoords=("axes fraction", "data"), ha="right", va="bottom",
                            fontsize=7, color="0.3")  # fmt: skip
        if len(self.scenes) > 1 and column == _SIGNALS[0][0]:
            ax.legend(fontsize=7, loc="upper right")
        return markers

    # ---- moving parts (Pillow) ---------------------------------------------------------------
    def _draw_vehicles(self, ax: Any, scene: Scene, i: int) -> tuple[tuple[int, ...], Any]:
        from PIL import ImageDraw

        panel = self.panels[id(ax)]
        sub = panel.canvas()
        draw = ImageDraw.Draw(sub, "RGBA")
        x1 = scene.value("vehicle_1_x", i)
        lo, hi = ax.get_xlim()
        marks = np.arange(math.floor(lo) - 2.0, hi + 2.0, 2.0) - (x1 % 2.0)  # show the motion
        ends = panel.px(np.column_stack([np.repeat(marks, 2), np.full(2 * marks.size, -0.06)]))
        for k in range(marks.size):
            ends[2 * k + 1] = (ends[2 * k + 1][0] + 0.8 * panel.scale(), ends[2 * k + 1][1])
            draw.line(ends[2 * k : 2 * k + 2], fill=self.ink("0.6"), width=3)
        radius = scene.vehicle.wheel_radius * panel.scale()
        for k in (2, 1):
            drawn = scene.vehicle_outline(k, i)
            if drawn is None:
                continue
            body, wheels = drawn
            # the body and its wheels' centres in one call of px
            n = len(body)
            points = panel.px(np.vstack([body, *wheels]) - [x1, 0.0])
            draw.polygon(points[:n], fill=self.ink(COLOURS[f"vehicle_{k}"], 0.6),
                         outline=self.ink("k"))  # fmt: skip
            for cx, cy in points[n:]:
                draw.ellipse([cx - radius, cy - radius, cx + radius, cy + radius],
                             fill=self.ink("0.2"), outline=self.ink("k"))  # fmt: skip
        force = scene.value("contact_vehicle_vehicle", i)
        if math.isfinite(force) and force > 0:
            self.fonts["small"].text(draw, (6, 4), f"vehicle contact {force / 1e3:.0f} kN",
                                     fill=self.ink("k"))  # fmt: skip
        return panel.box, sub

    def _draw_cabin(self, ax: Any, scene: Scene, i: int) -> tuple[tuple[int, ...], Any]:
        from PIL import ImageDraw

        panel = self.panels[id(ax)]
        sub = panel.canvas()
        draw = ImageDraw.Draw(sub, "RGBA")
        draw_cabin_pixels(draw, panel.px, panel.scale(), scene, i, ink=self.ink)
        fired = scene.value("headrest_actuator_force", i) > 0
        lines = []
        for column, label in (
            ("contact_head_headrest", "head–headrest"),
            ("contact_upper_body_backrest_upper", "back, upper"),
            ("seatbelt_torso_force", "torso belt"),
        ):
            value = scene.value(column, i)
            if math.isfinite(value):
                lines.append(f"{label:<14}{value:6.0f} N")
        self.fonts["mono"].text(draw, (6, 4), "\n".join(lines), fill=self.ink("k"))
        if fired:
            width = sub.size[0]
            self.fonts["label"].text(draw, (width - 6, 4), "headrest fired",
                                     fill=self.ink(COLOURS["cursor"]), anchor="ra")  # fmt: skip
        return panel.box, sub

    def _draw_cursors(self, i: int) -> list[tuple[tuple[int, ...], Any]]:
        """The signal panels' time cursors and markers, and the time: (box, picture) each."""
        from PIL import ImageDraw

        t = self.scenes[0].times[i] * 1e3
        drawn = []
        for ax, markers, spec in zip(self.plot_axes, self.markers, _SIGNALS, strict=True):
            panel = self.panels[id(ax)]
            cx, _ = panel.point(t, 0.0)
            # the cursor and markers reach a few pixels over the panel's edges: drawn in a
            # strip around the cursor, at the positions they have in the frame (the rest of
            # the panel is the picture's: converting a strip, not the panel, is a third of
            # the frame's YCbCr work saved)
            lo, top, hi, bottom = self._cursor_regions[id(ax)]
            middle = panel.box[0] + round(cx)
            box = (max(lo, middle - _STRIP), top, min(hi, middle + _STRIP + 1), bottom)
            sub = self.background.crop(box)
            draw = ImageDraw.Draw(sub, "RGBA")
            x0, y0, y1 = panel.box[0] - box[0], panel.box[1] - box[1], panel.box[3] - box[1]
            draw.line([(x0 + cx, y0), (x0 + cx, y1)], fill=self.ink(COLOURS["cursor"]), width=2)
            for scene, colour in markers:
                value = scene.value(spec[0], i) * spec[3]
                if not math.isfinite(value):
                    continue
                mx, my = panel.point(t, value)
                if 0 <= my <= y1 - y0:
                    draw.ellipse([x0 + mx - 4, y0 + my - 4, x0 + mx + 4, y0 + my + 4],
                                 fill=self.ink(colour), outline=self.ink("k"))  # fmt: skip
            drawn.append((box, sub))
        box, sub = self._time_region, self._time_picture.copy()
        draw = ImageDraw.Draw(sub, "RGBA")
        self.fonts["time"].text(draw, (self.size[0] // 2 - box[0], 14 - box[1]),
                                f"t = {t:5.0f} ms", fill=self.ink("k"), anchor="ma")  # fmt: skip
        drawn.append((box, sub))
        return drawn

    def _regions(self) -> None:
        """The boxes the cursors are drawn in (a strip of each), the time's box and picture."""
        margin = _STRIP  # [px] a marker's radius and the cursor's width, and one more
        width, height = self.size
        self._cursor_regions = {}
        for ax in self.plot_axes:
            x0, y0, x1, y1 = self.panels[id(ax)].box
            box = (max(0, x0 - margin), max(0, y0 - margin), min(width, x1 + margin),
                   min(height, y1 + margin))  # fmt: skip
            self._cursor_regions[id(ax)] = box
        font = self.fonts["time"]
        half = 0.5 * font.width("t = 00000 ms") + margin
        self._time_region = (int(width // 2 - half), 14 - margin, math.ceil(width // 2 + half),
                             14 + font.line_height + margin)  # fmt: skip
        self._time_picture = self.background.crop(self._time_region)

    # ---- frames ------------------------------------------------------------------------------
    def __len__(self) -> int:
        return min(len(s) for s in self.scenes)

    def regions(self, i: int) -> list[tuple[tuple[int, ...], Any]]:
        """What frame ``i`` changes in the picture: (box, Pillow image) pairs, in order."""
        drawn = []
        for scene, top, cabin in zip(self.scenes, self.vehicle_axes, self.cabin_axes, strict=True):
            drawn.append(self._draw_vehicles(top, scene, i))
            drawn.append(self._draw_cabin(cabin, scene, i))
        return drawn + self._draw_cursors(i)

    def render_image(self, i: int) -> Any:
        """Frame ``i`` as a Pillow image (RGB, or YCbCr for ``ycbcr``)."""
        image = self.background.copy()
        for box, picture in self.regions(i):
            image.paste(picture, box[:2])
        return image

    def yuv420(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frame ``i`` of a ``ycbcr`` animator as yuv420p planes (Y, Cb, Cr; Cb and Cr
        averaged over 2 x 2 pixels): the picture's planes, with only the changed regions
        converted (less than half the frame)."""
        y, cb, cr = (plane.copy() for plane in self._planes)
        for box, picture in self.regions(i):
            x0, y0, x1, y1 = box
            even = (x0 - x0 % 2, y0 - y0 % 2, x1 + x1 % 2, y1 + y1 % 2)
            if even != box:  # the chroma's 2 x 2 blocks: the region on its picture
                whole = self.background.crop(even)
                whole.paste(picture, (x0 - even[0], y0 - even[1]))
                x0, y0, x1, y1 = even
                picture = whole
            # one array of the region and one of its 2 x 2 reduction (Pillow's rounded mean),
            # each split into planes by numpy, not a Pillow image per channel
            y[y0:y1, x0:x1] = np.asarray(picture)[..., 0]
            half = np.asarray(picture.reduce(2))
            cb[y0 // 2 : y1 // 2, x0 // 2 : x1 // 2] = half[..., 1]
            cr[y0 // 2 : y1 // 2, x0 // 2 : x1 // 2] = half[..., 2]
        return y, cb, cr

    def render(self, i: int) -> np.ndarray:
        """Frame ``i`` as an RGB array (height, width, 3), uint8."""
        return np.asarray(self.render_image(i))

    def data_to_pixel(self, ax: Any, xz: np.ndarray) -> np.ndarray:
        """Pixel (column, row from the top) of data points ``xz`` (N, 2) of axes ``ax``."""
        panel = self.panels[id(ax)]
        rel = np.array(panel.px(xz))
        return rel + np.array(panel.box[:2])


def draw_cabin_pixels(
    draw: Any,
    px: Callable[[np.ndarray], list[tuple[float, float]]],
    scale: float,
    scene: Scene,
    i: int,
    *,
    outline_only: bool = False,
    ink: Ink = rgba,
) -> None:
    """Seat, interior and occupant of frame ``i`` onto a Pillow ``ImageDraw`` (RGBA).

    ``px`` maps vehicle-1-frame points (N, 2) [m] to pixels, ``scale`` is pixels per metre.
    ``outline_only`` draws every part as a coloured outline, no fill, so that what is under
    it (a test's camera frame) stays visible. ``ink`` gives the fills (RGB or YCbCr).
    """
    edge = ink(COLOURS["body_edge"])
    body = None if outline_only else ink(COLOURS["body"], 0.9)
    width = 2 if outline_only else 1
    fired = scene.value("headrest_actuator_force", i) > 0
    # every part's points first, mapped to pixels in one call of px (a pointwise map; called
    # per part, its array work was a third of a frame's geometry), then drawn in order
    parts: list[np.ndarray] = []

    def add(points: np.ndarray) -> int:
        parts.append(np.asarray(points, dtype=float).reshape(-1, 2))
        return len(parts) - 1

    pads = [(name, pad, add(pad.plane(i)) if pad.dotted else None,
             add(scene.pad_outline(name, i))) for name, pad in scene.pads.items()]  # fmt: skip
    guide = scene.stroke_guide(i)
    guide_at = add(guide) if guide is not None else None
    pelvis, torso = add(scene.pelvis_outline(i)), add(scene.torso_outline(i))
    patch, belt, neck = add(scene.chest_patch(i)), add(scene.belt(i)), add(scene.neck(i))
    centre = scene.head_centre(i)
    shapes = [p for p in (scene.shape("head", i), scene.shape("jaw", i)) if p is not None]
    profile = [add(outline) for outline in shapes]
    head = None if profile else add(centre[None, :])
    chin = add(np.array([centre, scene.chin(i)]))
    dots = add(scene.contact_points(i))
    flat = px(np.concatenate(parts)) if parts else []
    ends = np.cumsum([0] + [len(p) for p in parts]).tolist()
    pts = [flat[ends[k] : ends[k + 1]] for k in range(len(parts))]

    for name, pad, plane, outline in pads:
        colour = pad.colour
        if name == "headrest" and fired:
            colour = COLOURS["headrest_active"]
        if plane is not None:
            dotted(draw, pts[plane], ink(colour))
        alpha = 0.6 if name == "airbag" else 0.9
        if outline_only:
            draw.polygon(pts[outline], outline=ink(colour), width=width)
        else:
            draw.polygon(pts[outline], fill=ink(colour, alpha), outline=ink("k"))
    if guide_at is not None:
        g = pts[guide_at]
        draw.line(g, fill=ink(COLOURS["headrest_active"]), width=3)
        for x, y in g:
            draw.line([(x, y - 5), (x, y + 5)], fill=ink(COLOURS["headrest_active"]),
                      width=2)  # fmt: skip
    draw.polygon(pts[pelvis], fill=body, outline=edge, width=width)
    draw.polygon(pts[torso], fill=body, outline=edge, width=width)
    dotted(draw, pts[patch], edge, dash=3.0)
    draw.line(pts[belt], fill=ink(COLOURS["belt"]), width=4, joint="curve")
    draw.line(pts[neck], fill=edge, width=6, joint="curve")
    for outline in profile:  # the head's profile the contacts use (braincase and jaw)
        draw.polygon(pts[outline], fill=body, outline=edge, width=2)
    if head is not None:
        ((cx, cy),) = pts[head]
        r = scene.cabin.head_radius * abs(scale)
        draw.ellipse([cx - r, cy - r, cx + r, cy + r], fill=body, outline=edge, width=2)
    draw.line(pts[chin], fill=edge, width=2)
    for x, y in pts[dots]:  # the chin's among them
        draw.ellipse([x - 2.5, y - 2.5, x + 2.5, y + 2.5], fill=ink("k"))


# --------------------------------------------------------------------------------------------
# writing
# --------------------------------------------------------------------------------------------
def ffmpeg_executable() -> str | None:
    """The ffmpeg binary that imageio-ffmpeg ships, or None without the package."""
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


def animation_file_name() -> str:
    """``animation.mp4`` where the encoder is installed, else ``animation.gif``."""
    return MP4_FILE if ffmpeg_executable() is not None else GIF_FILE


def write_animation(scenes: Sequence[Scene], path: str | os.PathLike[str], title: str = "") -> Path:
    """Render the scenes side by side and write the video (MP4 or GIF by ``path``'s suffix)."""
    target = Path(path)
    if target.suffix not in (".mp4", ".gif"):
        raise ExportError(f"cannot write {target}: an animation is .mp4 or .gif")
    mp4 = target.suffix == ".mp4"
    animator = Animator(scenes, title=title, ycbcr=mp4)
    with atomic_path(target) as tmp:
        if mp4:
            planes = (animator.yuv420(i) for i in range(len(animator)))
            _write_mp4(planes, tmp, animator.size, ycbcr=True)
        else:
            _write_gif((animator.render_image(i) for i in range(len(animator))), tmp)
    return target


def _write_mp4(frames: Any, path: Path, size: tuple[int, int], ycbcr: bool = False) -> None:
    """Frames as H.264 (yuv420p, x264's fastest preset, constant quantiser 20) in an MP4:
    Pillow RGB images, or with ``ycbcr`` each frame's yuv420p planes (Y, Cb, Cr arrays, as
    Animator.yuv420)."""
    import imageio_ffmpeg

    writer = imageio_ffmpeg.write_frames(
        str(path),
        size,
        fps=FPS,
        codec="libx264",
        pix_fmt_in="yuv420p" if ycbcr else "rgb24",
        pix_fmt_out="yuv420p",
        quality=None,
        macro_block_size=16,
        ffmpeg_log_level="error",
        # the file has no suffix ffmpeg knows (a temporary name): say the container. One
        # encoder thread: the frames come at the drawing's pace, and x264's frame threads
        # cost ~10% more CPU (0.50 against 0.55 s for a run's 201 frames, load 8). A constant
        # quantiser instead of a rate factor: x264 then skips its per-frame complexity
        # analysis (rear_33kmh's 201 frames: 0.37 against 0.45 s of ffmpeg CPU, load 1.3),
        # and at 20 every frame is closer to what was drawn than CRF 26's (PSNR 52.7 dB on
        # average, the worst frame 52.1, against 52.6 and 49.4) in a 6% smaller file
        output_params=["-f", "mp4", "-qp", "20", "-preset", "ultrafast", "-threads", "1",
                       "-movflags", "+faststart"],
    )  # fmt: skip
    writer.send(None)
    process = _ffmpeg_process(writer)
    _widen_pipe(process)
    try:
        for frame in frames:
            if ycbcr:
                for plane in frame:
                    writer.send(np.ascontiguousarray(plane))
            else:
                writer.send(frame.tobytes())
    finally:
        writer.close()
    # imageio-ffmpeg does not check how ffmpeg ended: a failed encode (disk full while it
    # writes the index, a killed encoder) would leave a broken file to be renamed into place
    status = None if process is None else process.poll()
    if status not in (0, None):
        raise ExportError(f"cannot write {path}: ffmpeg ended with exit status {status}")


PIPE_SIZE = 1 << 20  # [bytes] Linux's default limit for an unprivileged process's pipe


def _ffmpeg_process(writer: Any) -> Any:
    """The ffmpeg process of imageio-ffmpeg's suspended writer (its local ``p``), or None
    (another imageio-ffmpeg)."""
    try:
        return writer.gi_frame.f_locals["p"]
    except (AttributeError, KeyError, TypeError):
        return None


def _widen_pipe(process: Any) -> None:
    """Give the pipe into ffmpeg (``process``, :func:`_ffmpeg_process`) 1 MB instead of 64 kB
    where the system allows it: a frame's 1.4 MB of planes then takes two writes and wake-ups
    of ffmpeg instead of 22, about 0.07 s of CPU less for a run's 201 frames (both processes
    together, measured at load 3). Nothing changes otherwise."""
    try:
        import fcntl

        fcntl.fcntl(process.stdin.fileno(), fcntl.F_SETPIPE_SZ, PIPE_SIZE)
    except (ImportError, AttributeError, TypeError, OSError, ValueError):
        pass  # not Linux, no process found, or a lower limit: the default pipe


def _write_gif(frames: Any, path: Path) -> None:
    images = [f.reduce(2).quantize(colors=128) for f in frames]
    if not images:
        raise ExportError(f"cannot write {path}: no frames")
    images[0].save(
        path, format="GIF", save_all=True, append_images=images[1:], duration=1000 // FPS, loop=0
    )


def write_run_animation(result: Any, folder: str | os.PathLike[str]) -> Path | None:
    """``animation.mp4`` (or ``.gif``) of one run into ``folder``; None when the run has fewer
    than two frames with finite positions (a solver failure in the first steps)."""
    name = getattr(result.scenario, "name", "")
    mode = result.settings.headrest_mode if result.settings is not None else ""
    title = f"{name}  ({mode} headrest)" if mode else str(name)
    if not result.complete:
        title += "  (incomplete: the solver stopped)"
    scene = run_scene(result)
    if len(scene) < 2:
        return None
    return write_animation([scene], Path(folder) / animation_file_name(), title=title)
