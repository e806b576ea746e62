"""The animation draws what the model computes: contact geometry, positions, and the video.

On a real run (rear 33 km/h, 0.3 s, shared with test_neck_loads through the ``crash`` cache)
and the frontal run of test_signs. Image checks find the head in rendered and decoded frames
and compare its position and size with the simulated head centre and radius.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from crashlab.errors import ExportError
from crashlab.export import animation as anim
from crashlab.model.contact import contact_force

SHORT = "collision.duration=0.3 s"  # head-restraint contact is over by about 0.2 s
BODY = np.array([int(anim.COLOURS["body"][k : k + 2], 16) for k in (1, 3, 5)])


@pytest.fixture(scope="module")
def rear(crash):
    return crash("rear_33kmh", SHORT).result


@pytest.fixture(scope="module")
def scene(rear):
    return anim.run_scene(rear)


def _gap_to_face(scene: anim.Scene, pad: str, points: np.ndarray, i: int) -> np.ndarray:
    _, n = scene.pads[pad].to_face(points, i)
    return n


def test_head_touches_the_headrest_exactly_when_the_model_pushes(rear):
    # "what touches is seen to touch": the drawn head (its braincase, the outline the contact
    # uses) reaches the headrest's contact face whenever the model's head-headrest force is
    # on, is clear of it when the force is off, and the drawn penetration is the one the
    # model's spring acts on (Eq. 14: f = k d at the deepest point, where the penetration
    # rate and so the damping term are zero).
    # at the solver's own steps: between them the output grid interpolates positions and forces
    # linearly, and at 3.6 m/s of approach one 2 ms step is 7 mm
    steps = np.arange(0.0, 0.3 + 1e-9, rear.scenario["solver.step"])
    scene = anim.run_scene(rear, "solver steps", times=steps)
    gaps = np.array(
        [_gap_to_face(scene, "headrest", scene.shape("head", i), i).min()
         for i in range(len(scene))]
    )  # fmt: skip
    force = scene.frames["contact_head_headrest"]
    assert (force > 50.0).any(), "the head must reach the headrest in this run"
    assert np.all(gaps[force > 0.0] < 0.0)
    assert np.all(force[gaps >= 0.0] == 0.0)
    i = int(np.argmin(gaps))
    k = rear.scenario["contacts.head_headrest.stiffness"]
    b = rear.scenario["contacts.head_headrest.damping"]
    # the deepest solver step is up to a step from the deepest instant, where the head still
    # moves (about 0.2 m/s): Eq. 14's b d' with d' the drawn penetration's central difference
    # over the two neighbouring steps. 2 %: that difference's error and the 48-gon, at most
    # 0.2 mm inside the ellipse (measured 0.19 %: 888.9 N against 850.9 + 36.3 N)
    rate = -(gaps[i + 1] - gaps[i - 1]) / (steps[i + 1] - steps[i - 1])
    assert force[i] == pytest.approx(-k * gaps[i] + b * rate, rel=0.02)
    # the pad's face is drawn indented by that penetration, through the head's rear point
    outline = scene.pad_outline("headrest", i)
    s, n = scene.pads["headrest"].to_face(outline, i)
    head = scene.shape("head", i)
    head_s, head_n = scene.pads["headrest"].to_face(head, i)
    front = n[np.argmin(np.abs(s[:25] - head_s[np.argmin(head_n)]))]
    assert front == pytest.approx(gaps[i], abs=2e-3)  # 2 mm: the face is sampled every 7.5 mm


def test_torso_back_lies_on_the_backrest_face(scene, rear):
    # the torso is drawn with its back edge through the two backrest contact points: at rest
    # (t = 0, settled) those points are within the contact's few-mm static compression of the
    # backrest face, not 12 cm (half the torso depth) in front of it as a centre line was
    torso = scene.torso_outline(0)
    back = torso[:2]  # lumbar and T1 corners of the back edge
    gaps = _gap_to_face(scene, "backrest", back, 0)
    assert np.all(np.abs(gaps) < 0.03)
    # the torso's two back contact points
    contacts = np.array([scene.site(f"torso_back_{k}", 0) for k in ("lower", "upper")])
    gaps = _gap_to_face(scene, "backrest", contacts, 0)
    force = [scene.frames[f"contact_upper_body_backrest_{k}"][0] for k in ("lower", "upper")]
    # settled: Eq. 14 with no penetration rate gives the force of the drawn compression
    law = [rear.scenario[f"contacts.upper_body_backrest.{k}"] for k in ("stiffness", "damping")]
    smooth = [rear.scenario[f"contacts.smoothing{k}"] for k in ("_width", "")]
    drawn = [contact_force(-g, 0.0, *law, *smooth) for g in gaps]
    # 2 %: the static settle leaves a small residual velocity
    assert drawn == pytest.approx(force, rel=0.02)


def test_the_drawn_pad_is_the_patch_the_head_touches(scene, rear):
    # The headrest is drawn as the model's bounded pad (issue 22): its face's ends are the
    # patch ends of the result's drawing, and at every frame they are where the run recorded
    # the pad's ends. Before, a literal +-0.09 m face about a 0.20 m pad was drawn 10 mm low
    # (its top end 20 mm below the recorded one).
    pad = scene.pads["headrest"]
    bottom, top = rear.drawing.patch("headrest_face")
    origin = rear.drawing.vehicle_1_cg  # the drawing is in vehicle 1's frame
    assert np.array_equal(pad.face, np.array([bottom - origin, top - origin]))
    assert not pad.dotted  # a bounded surface has no plane beyond it
    errors = []
    for i in range(len(scene)):
        face = pad.outline(i, None)[[0, len(pad.samples) - 1]]  # its ends, not indented
        ends = np.array([scene.point(f"headrest_{end}", i) for end in ("bottom", "top")])
        errors.append(np.abs(face - ends).max())
    # The pad rides the backrest and is placed from the backrest's recorded points. The
    # output grid interpolates every point linearly between solver steps (chords of a
    # rotation), so two bodies' points agree to second order in a step's rotation, not to
    # roundoff (measured: 3.3e-6 m at most, 1e-16 m where the frame is at a step); 1e-5 m is
    # 2000 times below the 20 mm the old face was off
    assert max(errors) < 1e-5


def test_frontal_scene_draws_dashboard_and_airbag(crash):
    scene = anim.run_scene(crash("frontal_35kmh").result)
    assert {"dashboard", "airbag"} <= set(scene.pads)
    c = scene.cabin
    # the pads' faces are the model's planes
    assert scene.pads["dashboard"].face[0][0] == pytest.approx(c.dashboard_face.point[0])
    assert scene.pads["airbag"].face[0][0] == pytest.approx(c.airbag_face.point[0])


def _head_in_image(
    image: np.ndarray, centre_px: np.ndarray, chin_px: np.ndarray, tol: int = 40
) -> tuple[np.ndarray, np.ndarray]:
    """The head's fill found in the image: its centre [px] and its two diameters [px].

    Measured along two perpendicular lines through the expected centre, each 45 degrees from
    the line to the chin (the only line drawn inside the head), from the centre out to where
    the fill colour ends.
    """
    to_chin = (chin_px - centre_px) / np.linalg.norm(chin_px - centre_px)
    found, widths = [], []
    for angle in (np.pi / 4, -np.pi / 4):
        c, s = np.cos(angle), np.sin(angle)
        u = np.array([c * to_chin[0] - s * to_chin[1], s * to_chin[0] + c * to_chin[1]])
        ends = []
        for sign in (1.0, -1.0):
            k = 4.0  # 2.8 px off the 2 px chin line, which begins at the centre
            while True:
                x, y = np.round(centre_px + sign * k * u).astype(int)
                if not np.all(np.abs(image[y, x].astype(int) - BODY) < tol):
                    break
                k += 0.5
            ends.append(sign * k)
        found.append(0.5 * (ends[0] + ends[1]) * u)
        widths.append(ends[0] - ends[1])
    assert min(widths) > 10, "the head's fill must be at the simulated head centre"
    return centre_px + found[0] + found[1], np.array(widths)


def _chord(poly: np.ndarray, centre: np.ndarray, u: np.ndarray) -> float:
    """Length [m] of the chord of a convex polygon through ``centre`` along unit ``u``."""
    ends = []
    for sign in (1.0, -1.0):
        d = sign * u
        best = np.inf
        for a, b in zip(poly, np.roll(poly, -1, axis=0), strict=True):
            e = b - a
            det = d[0] * -e[1] + e[0] * d[1]
            if abs(det) < 1e-15:
                continue
            r = a - centre
            t = (r[0] * -e[1] + e[0] * r[1]) / det
            w = (d[0] * r[1] - d[1] * r[0]) / det
            if t > 0.0 and 0.0 <= w <= 1.0:
                best = min(best, t)
        ends.append(best)
    return ends[0] + ends[1]


def test_rendered_head_is_at_the_simulated_position(scene):
    # the head is drawn as its profile (braincase and jaw): the braincase's fill is found
    # about its simulated centre, as wide as the simulated braincase along the search lines
    animator = anim.Animator([scene])
    ax = animator.cabin_axes[0]
    scale = animator.panels[id(ax)].scale()
    moved = []
    for i in (0, int(np.argmax(scene.frames["contact_head_headrest"])), len(scene) - 1):
        image = animator.render(i)
        braincase = scene.shape("head", i)
        centre_m = braincase.mean(axis=0)  # the ellipse's centre (evenly spaced vertices)
        expected = animator.data_to_pixel(ax, centre_m[None, :])[0]
        chin = animator.data_to_pixel(ax, scene.chin(i)[None, :])[0]
        centre, widths = _head_in_image(image, expected, chin)
        # 1.5 px: pixel rounding and the half-pixel steps of the search
        assert centre == pytest.approx(expected, abs=1.5)
        # the search stops on the 2 px outline, drawn inside the braincase: its chord - 2 px
        to_chin = (chin - expected) / np.linalg.norm(chin - expected)
        chords = []
        for angle in (np.pi / 4, -np.pi / 4):
            c, s = np.cos(angle), np.sin(angle)
            u_px = np.array([c * to_chin[0] - s * to_chin[1], s * to_chin[0] + c * to_chin[1]])
            u = np.array([u_px[0], -u_px[1]])  # pixel rows grow downward
            chords.append(_chord(braincase, centre_m, u) * scale - 2.0)
        assert widths == pytest.approx(chords, abs=2.0)
        moved.append(centre)
    assert abs(moved[1][0] - moved[0][0]) > 10  # the head moved back into the headrest


def test_mp4_planes_are_the_rgb_frame_converted(scene):
    # The MP4's frames are drawn in YCbCr and only the regions a frame changes are converted
    # (crashlab.export.animation): each must equal the RGB frame converted as a whole, with
    # its chroma averaged over 2 x 2 pixels. Tolerance 2 levels of 255: Pillow blends and
    # rounds to 8 bits in either colour space, so a blended pixel (antialiased text, the
    # translucent pads) may differ by one rounding on each side (measured: at most 1). Both
    # frames are made of the same regions; that the regions hold every moving part is the
    # head-finding tests' (and the MP4 test's) part.
    rgb, ycbcr = anim.Animator([scene]), anim.Animator([scene], ycbcr=True)
    height, width = rgb.size[1], rgb.size[0]
    contact = int(np.argmax(scene.frames["contact_head_headrest"]))
    for i in (0, contact, len(scene) - 1):
        whole = anim.to_ycbcr(rgb.render(i)).astype(float)
        half = whole.reshape(height // 2, 2, width // 2, 2, 3).mean(axis=(1, 3))
        y, cb, cr = ycbcr.yuv420(i)
        assert y.shape == (height, width) and cb.shape == cr.shape == (height // 2, width // 2)
        assert np.abs(y - whole[..., 0]).max() <= 2
        assert np.abs(cb - half[..., 1]).max() <= 2
        assert np.abs(cr - half[..., 2]).max() <= 2


def test_mp4_has_every_frame_and_shows_the_head(scene, tmp_path: Path):
    if anim.ffmpeg_executable() is None:
        pytest.skip("imageio-ffmpeg is not installed: animations are written as GIF")
    import imageio_ffmpeg

    short = anim.Scene(scene.drawing, scene.histories, scene.trigger_time, "short",
                       times=scene.times[:30])  # fmt: skip
    path = anim.write_animation([short], tmp_path / "a.mp4")
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = [np.frombuffer(f, np.uint8).reshape(meta["size"][1], meta["size"][0], 3)
              for f in reader]  # fmt: skip
    assert len(frames) == 30
    assert meta["fps"] == anim.FPS
    assert tuple(meta["size"]) == anim.SIZE
    animator = anim.Animator([short])
    ax = animator.cabin_axes[0]
    for i in (0, 29):
        braincase = short.shape("head", i).mean(axis=0)  # the drawn braincase's centre
        expected = animator.data_to_pixel(ax, braincase[None, :])[0]
        chin = animator.data_to_pixel(ax, short.chin(i)[None, :])[0]
        # H.264 shifts colours a little and blurs edges (4:2:0 chroma): wider tolerances
        centre, _ = _head_in_image(frames[i], expected, chin, tol=50)
        assert centre == pytest.approx(expected, abs=2.5)
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left


def test_mp4_frames_are_what_was_drawn(scene, tmp_path: Path):
    # The encoder's quantiser (crashlab.export.animation._write_mp4) sets how far the video is
    # from the drawn frames. Every decoded frame's planes must be within 51 dB PSNR of the
    # yuv420p planes that were drawn: measured 52.1 dB for the worst of rear_33kmh's 201 frames
    # at the constant quantiser 20, 49.4 dB with the earlier rate factor 26 (whose first frames
    # are the worst), so the bound keeps a margin of 1 dB and fails on a coarser encoding.
    if anim.ffmpeg_executable() is None:
        pytest.skip("imageio-ffmpeg is not installed: animations are written as GIF")
    import imageio_ffmpeg

    short = anim.Scene(scene.drawing, scene.histories, scene.trigger_time, "short",
                       times=scene.times[:30])  # fmt: skip
    path = anim.write_animation([short], tmp_path / "a.mp4")
    reader = imageio_ffmpeg.read_frames(str(path), pix_fmt="yuv420p", bits_per_pixel=12)
    next(reader)
    drawn = anim.Animator([short], ycbcr=True)
    worst = np.inf
    for i, frame in enumerate(reader):
        planes = np.concatenate([p.ravel() for p in drawn.yuv420(i)]).astype(float)
        decoded = np.frombuffer(frame, np.uint8).astype(float)
        mse = np.mean((decoded - planes) ** 2)
        worst = min(worst, 10 * np.log10(255.0**2 / mse))
    assert i == 29
    assert worst > 51.0


def test_a_failed_encode_is_an_error_and_leaves_no_file(scene, tmp_path: Path, monkeypatch):
    """imageio-ffmpeg does not check how ffmpeg ended; crashlab does. An encoder that takes
    every frame and then fails (exit status 3, as ffmpeg does when it cannot write the file's
    index) must not leave an animation.mp4 that looks complete."""
    if anim.ffmpeg_executable() is None:
        pytest.skip("imageio-ffmpeg is not installed: animations are written as GIF")
    failing = tmp_path / "ffmpeg"
    failing.write_text("#!/bin/sh\ncat > /dev/null\nexit 3\n")
    failing.chmod(0o755)
    monkeypatch.setenv("IMAGEIO_FFMPEG_EXE", str(failing))
    out = tmp_path / "out"
    out.mkdir()
    short = anim.Scene(scene.drawing, scene.histories, scene.trigger_time, "short",
                       times=scene.times[:3])  # fmt: skip
    with pytest.raises(ExportError, match="ffmpeg ended with exit status 3"):
        anim.write_animation([short], out / "a.mp4")
    assert list(out.iterdir()) == []  # neither the animation nor its temporary file
