"""The export's second process: the spreadsheet, the ISO-MME test and the visuals of a run,
written while the parent writes the YAML and the CSV (:class:`ExportWorker`).

On Linux the worker is a fork that does its jobs' slow imports (openpyxl, matplotlib) ahead,
while the parent solves; elsewhere, in a daemonic process, with ``CRASHLAB_SERIAL_EXPORT=1`` or
when the fork fails, the jobs run in-process. crashlab.export.write_results drives it.
"""

from __future__ import annotations

import importlib
import multiprocessing
import multiprocessing.connection
import os
import pickle
import signal
import sys
import threading
import traceback
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from crashlab.errors import ExportError
from crashlab.export import tables
from crashlab.export.tables import XLSX_FILE

if TYPE_CHECKING:  # pragma: no cover
    from crashlab.result import RunResult

ISOMME_FOLDER = "isomme"  # the run as an ISO-MME test (crashlab.export.isomme)


def _serial_export() -> bool:
    """``CRASHLAB_SERIAL_EXPORT`` set (not 0): everything written and drawn in-process."""
    return os.environ.get("CRASHLAB_SERIAL_EXPORT", "") not in ("", "0")


def _can_fork() -> bool:
    # fork is cheap and needs no re-import of crashlab; not on macOS/Windows, not inside
    # daemonic processes (which may not have children), not when the user asks for serial
    return (
        sys.platform.startswith("linux")
        and not multiprocessing.current_process().daemon
        and not _serial_export()
    )


def _die_with_parent(parent: int) -> None:
    """Linux: have the kernel SIGKILL this (forked) process when its parent dies.

    Without it, a parent killed mid-run (``kill -9``) leaves the plot child drawing into a
    folder nobody will use, and failing on the closed pipe with a traceback.
    """
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        pr_set_pdeathsig = 1  # <linux/prctl.h>
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL)
    except (OSError, AttributeError):  # pragma: no cover - no prctl: the EOF checks remain
        return
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(0)


def freeze_heap() -> None:
    """In a forked process that draws or writes and then ends: leave what it holds now (the
    parent's modules, the run's result, matplotlib) out of the garbage collector's full
    collections. Each of them scanned about 160,000 objects, 0.07-0.1 s of the visuals' CPU
    on rear_33kmh (0.025 s with them frozen; measured at load 5), and matplotlib's import
    about 0.05 s more. Never in the caller's own process: frozen objects that later become
    cyclic garbage are not freed. Called again, it adds what came since."""
    import gc

    gc.freeze()


def _reply(send: Any, message: tuple[str, Any]) -> None:
    """Send ``message`` to the parent; a parent that is gone is not an error worth a trace."""
    try:
        send.send(message)
    except (BrokenPipeError, ConnectionResetError, EOFError):
        os._exit(0)


def _write_plots(result: RunResult, folder: Path) -> list[Path]:
    # figures, animation and report.html, as the scenario's output.* fields ask
    return importlib.import_module("crashlab.export.plots").write_visuals(result, folder)


# The jobs an ExportWorker can do in its second process, named as the file (or, for the
# visuals, "plots") a partial run's export_problems then names. On rear_33kmh (2 cores):
# the parent's YAML + CSV + run.json take ~0.33 s, the worker's spreadsheet + ISO-MME ~0.28 s.
XLSX_JOB = XLSX_FILE  # the spreadsheet (openpyxl ~0.25 s to import, ~0.2 s to write)
ISOMME_JOB = ISOMME_FOLDER  # the ISO-MME test (~0.07 s)
VISUALS_JOB = "plots"  # the figures, animation and report page (matplotlib ~0.35 s)
_JOBS = (XLSX_JOB, ISOMME_JOB, VISUALS_JOB)


def _prepare_job(job: str) -> None:
    """The slow imports of ``job``, done by the worker before there is anything to write."""
    if job == XLSX_JOB:
        importlib.import_module("openpyxl")
    elif job == ISOMME_JOB:
        importlib.import_module("crashlab.export.isomme")
    else:
        importlib.import_module("crashlab.export.plots")


def _run_job(job: str, result: RunResult, folder: Path) -> list[Path]:
    # module attributes (not names imported above): a monkeypatched writer is the one used
    if job == XLSX_JOB:
        return [tables.write_xlsx(result, folder / XLSX_FILE)]
    if job == ISOMME_JOB:
        # the ISO/TS 13499 test other crash tools read: isomme/<name>.mme + Channel/
        isomme = importlib.import_module("crashlab.export.isomme")
        isomme.write_result_isomme(result, folder / ISOMME_FOLDER)
        return [folder / ISOMME_FOLDER]
    return _write_plots(result, folder)


class JobFailed(Exception):
    """A worker job's failure whose own exception could not be sent back: its text
    (``"RuntimeError: ..."``, the last line of the child's traceback)."""


def _sendable(error: BaseException) -> bool:
    """Whether ``error`` survives the pipe (pickled in the child, unpickled in the parent)."""
    try:
        pickle.loads(pickle.dumps(error))
    except Exception:  # noqa: BLE001 - any failure means: send its text instead
        return False
    return True


def _rewarn(caught: Sequence[tuple[str, Any]]) -> None:
    """Issue again in the parent the warnings a job raised in the child (the CLI shows them)."""
    for message, category in caught:
        if not (isinstance(category, type) and issubclass(category, Warning)):
            category = UserWarning
        warnings.warn(message, category, stacklevel=2)


class ExportWorker:
    """Writes a run's spreadsheet and ISO-MME test and draws its visuals in a second process,
    so that they overlap the YAML and CSV writing of the parent (two cores: about half the
    export).

    Start it early (``ExportWorker(jobs)`` before the solve): the child does its jobs' slow
    imports (openpyxl, matplotlib) while the parent solves, then waits for one
    ``submit(result, folder)`` and does its jobs in order. ``wait()`` returns every written
    path or raises the first failure; ``wait_jobs()`` gives each job's paths or exception.
    ``close()`` stops an unused child. Where forking is not possible (not Linux, a daemonic
    process, ``CRASHLAB_SERIAL_EXPORT=1``, or the fork itself failed) the jobs run in-process
    at ``wait()``.
    """

    TIMEOUT = 300.0  # s: PNGs ~0.3 s, an animation ~2 s; a child that takes this long is stuck

    def __init__(self, jobs: Sequence[str] = (VISUALS_JOB,)) -> None:
        if not jobs or any(j not in _JOBS for j in jobs):
            raise ValueError(f"ExportWorker jobs must be some of {list(_JOBS)}: {jobs}")
        self.jobs = tuple(jobs)
        self._job: tuple[RunResult, Path] | None = None
        self._process = None
        if not _can_fork():
            return
        context = multiprocessing.get_context("fork")
        # Pipe(duplex=False) returns (receiving end, sending end)
        child_in, to_child = context.Pipe(duplex=False)
        from_child, child_out = context.Pipe(duplex=False)
        process = context.Process(
            target=self._serve,
            # the kernel's parent-death signal follows the forking *thread*: only the main
            # thread lives as long as the process
            args=(
                self.jobs,
                child_in,
                child_out,
                (to_child, from_child),
                threading.current_thread() is threading.main_thread(),
            ),
            name="crashlab-export",
            daemon=True,
        )
        try:
            process.start()
        except OSError:  # no fork (process limit, memory): the jobs run here at wait()
            for end in (child_in, to_child, from_child, child_out):
                end.close()
            return
        finally:
            if process.pid is not None:
                child_in.close()
                child_out.close()
        self._process, self._to_child, self._from_child = process, to_child, from_child

    @staticmethod
    def _serve(
        jobs: tuple[str, ...],
        receive: Any,
        send: Any,
        parent_ends: tuple[Any, ...],
        bind_to_parent: bool = True,
    ) -> None:
        # Ctrl-C is the parent's to handle: it stops this child with close()
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        parent = os.getppid()
        if bind_to_parent:
            _die_with_parent(parent)
        for end in parent_ends:  # the fork copied them: close, or recv() never sees EOF
            end.close()
        freeze_heap()  # before the imports too: their collections scanned the parent's heap
        try:
            for job in jobs:
                _prepare_job(job)  # the slow part, done ahead
            result, folder = receive.recv()
            freeze_heap()  # and the result
        except (EOFError, OSError):  # the parent had nothing to write, or is gone
            return
        except BaseException:
            _reply(send, ("error", (None, traceback.format_exc())))
            return
        outcomes: dict[str, tuple[str, Any, list[tuple[str, Any]]]] = {}
        try:
            for job in jobs:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    try:
                        paths = [str(p) for p in _run_job(job, result, Path(folder))]
                        outcome: tuple[str, Any] = ("ok", paths)
                    except BaseException as error:  # everything goes back to the parent
                        if os.getppid() != parent:  # orphaned mid-job: nobody to tell, leave
                            return
                        text = traceback.format_exc()
                        outcome = ("error", (error if _sendable(error) else None, text))
                sent = [(str(w.message), w.category) for w in caught]
                outcomes[job] = (*outcome, sent)
            try:
                _reply(send, ("ok", outcomes))
            except Exception:  # a warning's category does not pickle: the text goes alone
                plain = {
                    job: (state, value, [(m, None) for m, _ in caught])
                    for job, (state, value, caught) in outcomes.items()
                }
                _reply(send, ("ok", plain))
        finally:
            try:
                send.close()
            except OSError:
                pass

    def submit(self, result: RunResult, folder: Path) -> None:
        """Start the jobs on ``result``, writing into ``folder``. A child that cannot take
        them (it died on its imports; a result that does not pickle) is stopped, and the
        jobs run in-process at ``wait_jobs()``."""
        self._job = (result, Path(folder))
        if self._process is None:
            return
        try:
            # the result travels pickled (a few MB, milliseconds)
            self._to_child.send((result, str(folder)))
        except Exception:  # noqa: BLE001 - the jobs then run here, with their own errors
            self._in_process()
            return
        self._to_child.close()

    def _in_process(self) -> None:
        """Stop the child (it has written nothing) and do the jobs here from now on."""
        self._to_child.close()
        self._process.join(timeout=5.0)
        if self._process.is_alive():
            self._process.terminate()
            self._process.join()
        self._from_child.close()
        self._process = None

    def _run_here(self) -> dict[str, list[Path] | BaseException]:
        assert self._job is not None
        out: dict[str, list[Path] | BaseException] = {}
        for job in self.jobs:
            try:
                out[job] = _run_job(job, *self._job)
            except Exception as error:  # noqa: BLE001 - returned, as from the child
                out[job] = error
        return out

    def wait_jobs(self) -> dict[str, list[Path] | BaseException]:
        """Each job's written paths, or the exception it raised (in job order).

        A child that failed before any job (on its imports) leaves them to this process.

        Raises:
            ExportError: the process died mid-job, or took TIMEOUT.
        """
        if self._job is None:
            raise ExportError("ExportWorker.wait() without submit()")
        if self._process is None:
            return self._run_here()
        ready = multiprocessing.connection.wait(
            [self._from_child, self._process.sentinel], timeout=self.TIMEOUT
        )
        if not ready:
            self.close()
            raise ExportError(f"the export process did not finish within {self.TIMEOUT:g} s")
        try:
            status, payload = self._from_child.recv()
        except (EOFError, OSError):
            self._process.join()
            raise ExportError(
                f"the export process died (exit code {self._process.exitcode})"
            ) from None
        except Exception as error:  # noqa: BLE001 - a reply that does not unpickle
            self.close()
            raise ExportError(f"the export process's reply could not be read: {error}") from None
        self._process.join()
        if status != "ok":  # the child failed before any job (its imports): the jobs run here
            self._from_child.close()
            self._process = None
            return self._run_here()
        out: dict[str, list[Path] | BaseException] = {}
        for job, (state, value, caught) in payload.items():
            _rewarn(caught)
            if state == "ok":
                out[job] = [Path(p) for p in value]
                continue
            error, text = value
            if error is None:
                error = JobFailed(text.strip().splitlines()[-1])
            if hasattr(error, "add_note"):
                error.add_note(f"in the export process:\n{text}")
            out[job] = error
        return out

    def wait(self) -> list[Path]:
        """Every written path, in job order; raises the first job's failure."""
        paths: list[Path] = []
        for outcome in self.wait_jobs().values():
            if isinstance(outcome, BaseException):
                raise outcome
            paths += outcome
        return paths

    def close(self) -> None:
        """Stop the child if it is still running (nothing submitted, or cancelled)."""
        if self._process is None:
            return
        if not self._job:
            # an unused child sees end-of-file once its imports are done, and leaves
            self._to_child.close()
            self._process.join(timeout=5.0)
        if self._process.is_alive():  # cancelled mid-job, or stuck
            self._process.terminate()
            self._process.join()
