"""Visuals (figures, animation, report page) drawn by a detached process after the run returns.

The run's numbers (tables, ISO-MME, ``scenario.resolved.yaml``, ``run.json``) are complete when
:func:`crashlab.export.write_results` returns; with ``wait_visuals=False`` the visuals are
drawn afterwards by a process that outlives the command (Linux only: elsewhere they are drawn
before the return, as with ``wait_visuals=True``). The rules that keep this safe:

- The results folder still appears whole (built in a temporary sibling, then renamed); the
  folder holds :data:`~crashlab.runtime.locks.VISUALS_PENDING` and ``run.json`` says
  ``"visuals": {"status": "pending"}`` while the visuals are drawn.
- The drawing process holds an ``flock`` on that marker from before the folder is swapped in
  until it has finished; the kernel drops the lock however the process ends. A later run into
  the same folder waits for the lock before it swaps its own folder in
  (:func:`crashlab.runtime.locks.wait_for_visuals`), so nothing is drawn into a folder being
  replaced and no old folder is left half-deleted.
- It writes through a descriptor of the folder it was started for (``/proc/<pid>/fd/<n>``),
  never through the folder's path, and each file under a temporary name, renamed when whole.
- When done it rewrites ``run.json`` (atomically: ``visuals.status`` ``complete`` or
  ``failed``, with the files, the error and its CPU time), writes ``visuals.error`` (the
  traceback) on a failure, and only then removes the marker. A marker whose lock is free means
  the drawing process died (``kill -9``): :func:`visuals_status` says ``abandoned``.

:class:`Visuals` is the caller's handle: ``wait()`` blocks until the drawing is done (in any
process: it waits on the lock, not on a child) and returns the files, or raises ExportError.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time
import traceback
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

from crashlab.errors import ExportError
from crashlab.runtime.atomic import RESULTS_MARKER, atomic_write_text, remove_unfinished
from crashlab.runtime.locks import (
    DRAW_TIMEOUT,
    MARKER_ABSENT,
    MARKER_FREE,
    MARKER_HELD,
    RECORD_GRACE,
    VISUALS_PENDING,
    claim_file,
    fcntl,
    visuals_marker,
    wait_for_visuals,
)

if TYPE_CHECKING:  # pragma: no cover
    from crashlab.result import RunResult

VISUALS_ERROR = "visuals.error"  # the drawing process's traceback, when it failed
RUN_FILE = RESULTS_MARKER
PENDING, COMPLETE, FAILED, ABANDONED, NONE = "pending", "complete", "failed", "abandoned", "none"


def can_detach() -> bool:
    """Whether visuals can be drawn by a detached process here (Linux: fork, flock, /proc)."""
    return fcntl is not None and os.path.isdir("/proc/self/fd")


def claim_marker(folder: Path) -> int:
    """Create ``folder/visuals.pending`` (what it means, for a reader who finds it) and lock
    it; the returned descriptor holds the lock. Raises OSError where files cannot be locked
    (``can_detach`` is False there)."""
    fd = claim_file(
        folder / VISUALS_PENDING,
        "The figures, animation and report page of this run are still being drawn by a\n"
        "background process; this file goes when they are done (run.json 'visuals' then says\n"
        "complete or failed). If it stays, that process died: run the scenario again.\n",
    )
    if fd is None:
        raise OSError(f"cannot lock {folder / VISUALS_PENDING}")
    return fd


def detach(
    result: RunResult, dir_fd: int, lock_fd: int, draw: Callable[[RunResult, Path], list[Path]]
) -> int:
    """Fork a process (reparented to init) that draws ``result``'s visuals into the folder of
    ``dir_fd``; return its pid. The lock on ``lock_fd`` passes to it (the caller closes its
    copy). Raises OSError when it cannot fork (nothing started, the caller draws itself)."""
    ready_r, ready_w = os.pipe()
    first = os.fork()
    if first == 0:  # pragma: no cover - runs in the child (covered by the tests' outcomes)
        try:
            os.close(ready_r)
            os.setsid()  # no controlling terminal: closing it (SIGHUP) does not stop the drawing
            second = os.fork()
            if second == 0:
                os.write(ready_w, f"{os.getpid()}\n".encode())
                os.close(ready_w)
                _draw_and_finish(result, dir_fd, lock_fd, draw)
            os._exit(0)
        except BaseException:  # noqa: BLE001 - a forked child never returns into the caller
            os._exit(1)
    os.close(ready_w)
    try:
        os.waitpid(first, 0)  # the intermediate child exits at once: no zombie is left
        text = os.read(ready_r, 64).decode().strip()
    finally:
        os.close(ready_r)
    if not text:
        raise OSError("the process that draws the visuals could not be started")
    return int(text)


def _timed_out(signum, frame) -> None:  # pragma: no cover - runs in the detached process
    """The drawing took DRAW_TIMEOUT: fail it (recorded in the folder by draw_in_process);
    should recording hang too, the default SIGALRM action ends the process RECORD_GRACE
    later (its marker then reads as abandoned)."""
    signal.signal(signal.SIGALRM, signal.SIG_DFL)
    signal.alarm(RECORD_GRACE)
    raise TimeoutError(f"drawing the visuals took more than {DRAW_TIMEOUT:g} s")


def _draw_and_finish(
    result: RunResult, dir_fd: int, lock_fd: int, draw: Callable[[RunResult, Path], list[Path]]
) -> None:  # pragma: no cover - runs in the detached process
    """Body of the detached process: draw, record the outcome in the folder, release, exit.

    ``lock_fd`` is only held (the lock goes when this process ends, however it ends)."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        signal.signal(signal.SIGHUP, signal.SIG_IGN)
        # bounded like the waited-for plot worker: a drawing stuck (e.g. on a lock a thread of
        # the caller held at the fork) would hold the folder's lock, and every later run into
        # it would wait for nothing
        signal.signal(signal.SIGALRM, _timed_out)
        signal.alarm(int(DRAW_TIMEOUT))
        # The command's stdout/stderr may be a pipe its caller reads to the end: holding it
        # open would make the caller wait for the drawing after all.
        null = os.open(os.devnull, os.O_RDWR)
        for fd in (0, 1, 2):
            os.dup2(null, fd)
        os.close(null)
        _close_pipes(keep=(dir_fd, lock_fd))
        # fresh stream objects: a thread of the caller (a spinner) may have held the old ones'
        # locks at the fork, and that thread does not exist here to release them
        sys.stdout = sys.stderr = open(os.devnull, "w")  # noqa: SIM115 - lives until _exit
        warnings.simplefilter("ignore")  # nobody reads them
        from crashlab.export.worker import freeze_heap

        freeze_heap()  # this process ends when the drawing does
        code = 0 if draw_in_process(result, dir_fd, draw) == COMPLETE else 1
    finally:
        os._exit(code)  # never back into the caller's code (this is a fork of it)


def _cpu() -> float:
    import resource  # POSIX only, like the detached drawing (Windows draws before the return)

    usage = (resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN))
    return sum(u.ru_utime + u.ru_stime for u in usage)


def draw_in_process(
    result: RunResult, dir_fd: int, draw: Callable[[RunResult, Path], list[Path]]
) -> str:
    """Draw into the folder of ``dir_fd``, record the outcome in its run.json (and
    ``visuals.error``), then remove its marker; return the status (complete or failed)."""
    folder = Path(f"/proc/{os.getpid()}/fd/{dir_fd}")  # this folder, wherever it is now
    start, cpu = time.perf_counter(), _cpu()
    status, names, error = FAILED, [], None
    try:
        names = [p.name for p in draw(result, folder)]
        status = COMPLETE
    except BaseException as exc:  # noqa: BLE001 - recorded in the folder
        error = f"{type(exc).__name__}: {exc}"
        try:
            atomic_write_text(folder / VISUALS_ERROR, traceback.format_exc())
        except Exception:  # noqa: BLE001 - the folder is gone: nobody to tell
            pass
    record: dict[str, Any] = {
        "status": status,
        "files": names,
        "seconds": round(time.perf_counter() - start, 3),
        "cpu_seconds": round(_cpu() - cpu, 3),  # user + system, with ffmpeg's
    }
    if error is not None:
        record["error"] = error
        record["error_file"] = VISUALS_ERROR
    try:
        _update_run_json(folder, record)
    except (OSError, ValueError):  # the folder is gone (or its run.json): nobody to tell
        status = FAILED
    finally:
        try:
            os.unlink(VISUALS_PENDING, dir_fd=dir_fd)
        except OSError:
            pass
    return status


def _close_pipes(keep: tuple[int, ...]) -> None:  # pragma: no cover - detached process
    """Close inherited pipes and sockets (a caller waiting for their end would wait for us)."""
    import stat

    for name in os.listdir("/proc/self/fd"):
        fd = int(name)
        if fd <= 2 or fd in keep:
            continue
        try:
            mode = os.fstat(fd).st_mode
        except OSError:
            continue
        if stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode):
            try:
                os.close(fd)
            except OSError:
                pass


def _update_run_json(folder: Path, record: dict[str, Any]) -> None:
    path = folder / RUN_FILE
    info = json.loads(path.read_text(encoding="utf-8"))
    info["visuals"] = record
    files = [n for n in info.get("files", []) if n != VISUALS_PENDING]
    files += [n for n in record["files"] if n not in files]  # as a waited run lists them
    info["files"] = files
    atomic_write_text(path, json.dumps(info, indent=2, allow_nan=False) + "\n")


def visuals_status(folder: str | os.PathLike[str]) -> str:
    """``pending`` (being drawn), ``complete``, ``failed``, ``abandoned`` (the drawing process
    died) or ``none`` (no visuals asked, or a folder from before this record existed).

    An abandoned folder is cleaned of what the dead process left half-written."""
    status = _status(Path(folder), None)[0]
    if status == ABANDONED:
        clean_abandoned_folder(Path(folder))
    return status


def clean_abandoned_folder(folder: Path) -> bool:
    """Remove the hidden half-written files (``.<name>.tmp-*``) a killed drawing process
    left in the results folder ``folder``: only if it is a results folder (run.json) whose
    visuals marker is there and free (no live process draws). True if it was one."""
    if visuals_marker(folder) != MARKER_FREE or not (folder / RUN_FILE).is_file():
        return False
    try:
        remove_unfinished(folder)
    except OSError:
        return False  # a read-only folder: the status still says abandoned
    return True


def clean_abandoned(parent: Path) -> list[Path]:
    """:func:`clean_abandoned_folder` on each results folder in ``parent`` (a run's --out):
    a drawing killed with ``kill -9`` leaves its half-written animation nowhere for long."""
    try:
        entries = [e for e in os.scandir(parent) if not e.name.startswith(".")]
    except OSError:
        return []
    return [
        Path(e.path)
        for e in entries
        if e.is_dir(follow_symlinks=False) and clean_abandoned_folder(Path(e.path))
    ]


def _status(folder: Path, dir_fd: int | None) -> tuple[str, dict[str, Any]]:
    """The status and, once the drawing is over, run.json's visuals record ({} otherwise)."""
    marker = visuals_marker(folder, dir_fd)
    if marker == MARKER_HELD:
        return PENDING, {}
    try:
        if dir_fd is None:
            fd = os.open(folder / RUN_FILE, os.O_RDONLY)
        else:
            fd = os.open(RUN_FILE, os.O_RDONLY, dir_fd=dir_fd)
        with os.fdopen(fd, encoding="utf-8") as file:
            record = json.load(file).get("visuals") or {}
    except (OSError, ValueError):
        return (NONE if marker == MARKER_ABSENT else ABANDONED), {}
    status = record.get("status", NONE)
    if status == PENDING:  # the marker went, or its lock is free, and nothing was recorded
        return ABANDONED, record
    return status, record


class Visuals:
    """The visuals of one results folder being drawn by a detached process.

    Opened on the folder itself (a descriptor), so a later run that replaces the folder at the
    same path does not confuse it.
    """

    def __init__(self, folder: Path, dir_fd: int, pid: int | None) -> None:
        self.folder = Path(folder)
        self.pid = pid
        self._dir_fd = dir_fd

    def __del__(self) -> None:
        fd, self._dir_fd = getattr(self, "_dir_fd", None), None
        if fd is not None:
            os.close(fd)

    def status(self) -> str:
        """As :func:`visuals_status`, for the folder this handle was made for."""
        if self._dir_fd is None:
            raise ExportError("Visuals handle used after close()")
        return _status(self.folder, self._dir_fd)[0]

    def done(self) -> bool:
        """True once the drawing process has finished (or died)."""
        return self.status() != PENDING

    def wait(self, timeout: float | None = None) -> list[Path]:
        """Block until the visuals are drawn; return their paths (in ``folder``).

        Raises:
            ExportError: the drawing failed (its message; the traceback is in
                ``visuals.error``), the process died, or ``timeout`` [s] passed.
        """
        if self._dir_fd is None:
            raise ExportError("Visuals handle used after close()")
        if not wait_for_visuals(self.folder, timeout, self._dir_fd):
            raise ExportError(
                f"{self.folder}: the visuals were not drawn within {timeout:g} s "
                f"(process {self.pid})"
            )
        status, record = _status(self.folder, self._dir_fd)
        if status == COMPLETE:
            return [self.folder / name for name in record.get("files", [])]
        if status == FAILED:
            raise ExportError(
                f"{self.folder}: drawing the visuals failed: {record.get('error')} "
                f"(traceback in {VISUALS_ERROR})"
            )
        raise ExportError(
            f"{self.folder}: the process drawing the visuals ended without finishing them "
            f"(status {status})"
        )

    def close(self) -> None:
        """Release the folder descriptor (the drawing goes on)."""
        self.__del__()
