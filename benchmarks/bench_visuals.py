"""Where a run's visuals go: import, figures, the animation's parts, the page (CPU, in-process).

    python benchmarks/bench_visuals.py [--repeat 3] [--source DIR]

One run of rear_33kmh is simulated, then its visuals are drawn ``--repeat`` times in this
process, each part timed by CPU (user + system; ffmpeg's from ``RUSAGE_CHILDREN``); minimums
over the repeats (the least disturbed by other jobs), with the load average. The first
repeat's import of the drawing modules (matplotlib) is reported on its own; the static
picture of the animation is drawn after the figures, as in a run (matplotlib warmed up).
``--source DIR``: another crashlab package (``git archive <commit> crashlab``), for before/after.
Where the package's drawing processes freeze their heap for the garbage collector
(``crashlab.export.worker.freeze_heap``), this process does so too after the simulation.
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time
from pathlib import Path

from _source import ROOT  # importing it sets the import path (before crashlab)


def cpu_self() -> float:
    usage = resource.getrusage(resource.RUSAGE_SELF)
    return usage.ru_utime + usage.ru_stime


def cpu_children() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def frames_and_encoder(animation, result, out: Path) -> dict[str, float]:
    """The animation's parts: its static picture, the frames (drawing and handing them to
    ffmpeg, this process) and ffmpeg's encoding (its process)."""
    scene = animation.run_scene(result)
    start = cpu_self()
    ycbcr = hasattr(animation.Animator, "yuv420")  # the code before issue 24 drew RGB
    animator = animation.Animator([scene], ycbcr=ycbcr) if ycbcr else animation.Animator([scene])
    static = cpu_self() - start
    start, child = cpu_self(), cpu_children()
    if ycbcr:
        frames = (animator.yuv420(i) for i in range(len(animator)))
        animation._write_mp4(frames, out / "a.mp4", animator.size, ycbcr=True)
    else:
        frames = (animator.render_image(i) for i in range(len(animator)))
        animation._write_mp4(frames, out / "a.mp4", animator.canvas.get_width_height())
    return {
        "animation: static picture (matplotlib)": static,
        "animation: frames (Pillow, to the pipe)": cpu_self() - start,
        "animation: ffmpeg (x264)": cpu_children() - child,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--source", type=Path, help="another crashlab package")
    args = parser.parse_args()
    import crashlab
    from crashlab.pipeline import simulate
    from crashlab.scenario import load_scenario

    result = simulate(load_scenario(ROOT / "scenarios" / "rear_33kmh.yaml"))
    from crashlab.export import worker

    freeze = getattr(worker, "freeze_heap", None)  # as this package's drawing process does
    if freeze is not None:
        freeze()
    start = cpu_self()
    from crashlab.export import animation, page, plots

    imported = cpu_self() - start
    out = Path(tempfile.mkdtemp(prefix="bench-visuals-"))
    best: dict[str, float] = {}
    for _ in range(args.repeat):
        times: dict[str, float] = {}
        start = cpu_self()
        plots.write_plots(result, out)
        times["figures (5 PNGs)"] = cpu_self() - start
        times.update(frames_and_encoder(animation, result, out))
        start = cpu_self()
        page.write_run_page(result, out, out / "a.mp4")
        times["page (report.html)"] = cpu_self() - start
        for key, value in times.items():
            best[key] = min(best.get(key, value), value)
    print(f"bench_visuals.py, crashlab from {Path(crashlab.__file__).parent}, "
          f"{time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}")  # fmt: skip
    print(f"CPU [s], minimum of {args.repeat} (load {os.getloadavg()[0]:.2f} at the end)")
    print(f"  {'import of the drawing modules (once)':42s} {imported:6.3f}")
    for key, value in best.items():
        print(f"  {key:42s} {value:6.3f}")
    print(f"  {'sum':42s} {imported + sum(best.values()):6.3f}")


if __name__ == "__main__":
    main()
