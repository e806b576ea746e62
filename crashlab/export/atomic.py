"""Atomic writes: a reader sees either the old file (or folder) or the complete new one.

Files are written under a temporary name in the *same* directory and moved into place with
``os.replace``; the rename is atomic only within one file system, which is why the temporary
file is never put in ``/tmp``.

A whole results folder is built in a hidden sibling directory and swapped in when complete
(see :func:`atomic_directory`). While it is built, that directory holds an owner file locked
by the builder (``flock``: the kernel drops the lock when the process dies, however it dies),
so a later run can tell an abandoned temporary folder (``kill -9``, power loss) from one that
another process is still writing, and removes only the abandoned ones it made itself.
"""

from __future__ import annotations

import os
import re
import secrets
import shutil
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from crashlab.errors import ExportError

# A folder is only replaced if it is empty or carries this file, i.e. it looks like an earlier
# crashlab results folder; this stops ``--out ~`` or ``--out .`` from wiping unrelated files.
RESULTS_MARKER = "run.json"

# Inside a temporary results folder while it is built; locked by the process building it.
OWNER_FILE = ".crashlab-owner"
# Inside a results folder whose visuals a detached process still draws; locked by that process
# (crashlab.export.visuals). A folder is not replaced or removed while its lock is held.
VISUALS_PENDING = "visuals.pending"
# A detached drawing is stopped after DRAW_TIMEOUT and killed RECORD_GRACE later if recording
# its failure hangs (crashlab.export.visuals); a later run waits as long as it can hold the lock.
DRAW_TIMEOUT = 300.0  # s (figures ~1 s, video ~3 s here)
RECORD_GRACE = 30  # s
VISUALS_WAIT = DRAW_TIMEOUT + RECORD_GRACE  # s: longest wait for another process's drawing
# the names _temp_sibling gives: ``.<name>.<kind>-<8 hex>``
_TEMP_DIR = re.compile(r"\..+\.tmp-[0-9a-f]{8}")  # a folder (or file) being built
_TEMP_ANY = re.compile(r"\..+\.(tmp|old)-[0-9a-f]{8}")  # ... or one being swapped out

try:  # POSIX; elsewhere temporary folders are not claimed, and never cleaned up
    import fcntl
except ImportError:  # pragma: no cover - Windows
    fcntl = None  # type: ignore[assignment]


def _temp_sibling(path: Path, kind: str) -> Path:
    """A fresh hidden name next to ``path`` (``.<name>.<kind>-<random>``)."""
    return path.with_name(f".{path.name}.{kind}-{secrets.token_hex(4)}")


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path next to ``path``; move it onto ``path`` when the block succeeds.

    The temporary file is created empty (with ``O_EXCL``, so concurrent writers cannot collide,
    and with the usual umask-derived permissions) and may be overwritten by any writer that
    takes a file name (``DataFrame.to_csv``, ``Workbook.save``, ...). If the block raises, the
    temporary file is removed and ``path`` is left as it was.

    Raises:
        ExportError: the temporary file could not be created or moved into place.
    """
    target = Path(path)
    tmp = _temp_sibling(target, "tmp")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        # 0o666 & ~umask, like open(..., "w"); tempfile.mkstemp would give 0o600.
        os.close(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
    except OSError as exc:
        raise ExportError(f"cannot write {target}: {exc.strerror or exc}") from exc
    try:
        yield tmp
        os.replace(tmp, target)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)
        if isinstance(exc, OSError):
            raise ExportError(f"cannot write {target}: {exc.strerror or exc}") from exc
        raise


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; return ``path`` as a Path."""
    target = Path(path)
    with atomic_path(target) as tmp:
        tmp.write_bytes(data)
    return target


def atomic_write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """Write ``text`` to ``path`` atomically (newlines written as given); return the Path."""
    return atomic_write_bytes(path, text.encode(encoding))


def _is_results_folder(path: Path) -> bool:
    return (path / RESULTS_MARKER).is_file()


def _check_replaceable(path: Path, is_earlier: Callable[[Path], bool]) -> None:
    """Refuse to replace anything that is not an earlier output folder (or empty)."""
    if not path.exists() and not path.is_symlink():
        return
    if path.is_symlink() or not path.is_dir():
        raise ExportError(f"cannot write results to {path}: it exists and is not a folder")
    if is_earlier(path):
        return
    if any(path.iterdir()):
        raise ExportError(
            f"cannot write results to {path}: the folder is not empty and holds no "
            f"{RESULTS_MARKER}, so it does not look like a crashlab results folder; "
            "choose another output folder or empty it"
        )


def claim_file(path: Path, text: str) -> int | None:
    """Create ``path`` holding ``text`` and ``flock`` it; the returned descriptor holds the
    lock (None, and no file, on a file system without locks). Only for a file in a folder
    crashlab is building: nobody else can have it."""
    if fcntl is None:
        return None
    fd = os.open(path, os.O_CREAT | os.O_RDWR, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)  # fresh folder: nobody else has it
    except OSError:  # a file system without locks
        os.close(fd)
        path.unlink(missing_ok=True)
        return None
    os.write(fd, text.encode())  # for a curious reader; the lock is what counts
    return fd


def _claim(folder: Path) -> int | None:
    """Create and lock ``folder``'s owner file (None: no flock; the folder is then never
    cleaned up by another run)."""
    return claim_file(folder / OWNER_FILE, f"{os.getpid()}\n")


def _release(folder: Path, fd: int | None) -> None:
    if fd is None:
        return
    try:
        (folder / OWNER_FILE).unlink(missing_ok=True)
    finally:
        os.close(fd)


MARKER_ABSENT, MARKER_FREE, MARKER_HELD = "absent", "free", "held"


def visuals_marker(folder: Path, dir_fd: int | None = None) -> str:
    """The state of ``folder``'s visuals marker: MARKER_HELD (a live process draws),
    MARKER_FREE (there, but its process is gone) or MARKER_ABSENT. ``dir_fd``: the folder's
    open descriptor, to probe that folder even if another has since taken its path."""
    if fcntl is None:
        return MARKER_ABSENT
    try:
        if dir_fd is None:
            fd = os.open(folder / VISUALS_PENDING, os.O_RDONLY | os.O_NOFOLLOW)
        else:
            fd = os.open(VISUALS_PENDING, os.O_RDONLY | os.O_NOFOLLOW, dir_fd=dir_fd)
    except OSError:
        return MARKER_ABSENT
    return MARKER_HELD if lock_held_elsewhere(fd) else MARKER_FREE


def visuals_being_drawn(folder: Path, dir_fd: int | None = None) -> bool:
    """Whether a live process holds the lock on ``folder``'s visuals marker."""
    return visuals_marker(folder, dir_fd) == MARKER_HELD


def lock_held_elsewhere(fd: int) -> bool:
    """Whether another process holds an exclusive flock on the open file ``fd`` (which this
    closes): the drawing process holds its marker's lock until it ends, however it ends."""
    try:
        fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
    except OSError:
        return True
    finally:
        os.close(fd)
    return False


def wait_for_visuals(
    folder: Path, timeout: float | None = VISUALS_WAIT, dir_fd: int | None = None
) -> bool:
    """Wait until no process draws into ``folder`` any more (None: however long it takes);
    False if ``timeout`` [s] passed. ``dir_fd`` as in :func:`visuals_marker`."""
    deadline = None if timeout is None else time.monotonic() + timeout
    delay = 0.005
    while visuals_being_drawn(folder, dir_fd):
        if deadline is not None and time.monotonic() > deadline:
            return False
        time.sleep(delay)
        delay = min(2 * delay, 0.1)
    return True


def clean_stale_temporaries(parent: str | os.PathLike[str]) -> list[Path]:
    """Remove abandoned temporary results folders in ``parent``; return what was removed.

    Only folders named like crashlab's (``.<name>.tmp-<8 hex>``) that hold crashlab's owner
    file are candidates, and only those whose owner lock can be taken -- i.e. whose builder
    is gone. Anything else (another process's folder in progress, a user's folder, an older
    crashlab's folder without an owner file) is left alone.
    """
    removed: list[Path] = []
    if fcntl is None:
        return removed
    try:
        entries = list(os.scandir(parent))
    except OSError:
        return removed
    for entry in entries:
        if not _TEMP_DIR.fullmatch(entry.name) or not entry.is_dir(follow_symlinks=False):
            continue
        folder = Path(entry.path)
        if visuals_being_drawn(folder):  # its builder is gone, its drawing process is not
            continue
        try:
            fd = os.open(folder / OWNER_FILE, os.O_RDWR | os.O_NOFOLLOW)
        except OSError:  # no owner file: not ours to judge
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:  # still held: its builder is alive
            os.close(fd)
            continue
        try:
            shutil.rmtree(folder)
            removed.append(folder)
        except OSError:
            pass
        finally:
            os.close(fd)
    return removed


def remove_unfinished(folder: Path) -> None:
    """Remove from ``folder`` -- one crashlab is building, never another -- what its atomic
    writers left unfinished when the process writing them was killed: their hidden
    temporaries (``.<name>.tmp-*``, ``.<name>.old-*``). Finished files stay."""
    for entry in folder.iterdir():
        if _TEMP_ANY.fullmatch(entry.name):
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry, ignore_errors=True)
            else:
                entry.unlink(missing_ok=True)


@contextmanager
def atomic_directory(
    path: str | os.PathLike[str], is_earlier: Callable[[Path], bool] = _is_results_folder
) -> Iterator[Path]:
    """Yield a temporary sibling folder; swap it in place of ``path`` when the block succeeds.

    Order of the swap: the old folder is renamed aside, the new one renamed to ``path``, and
    only then is the old one deleted, so complete results exist at every moment (between the
    two renames -- microseconds -- they are under the hidden ``.<name>.old-*`` name). If the
    block raises, the temporary folder is removed and the previous results stay untouched; if
    the second rename fails, the old folder is put back.

    An existing ``path`` is only replaced if it is empty or ``is_earlier(path)`` says it is an
    earlier output of the same kind (default: it contains ``run.json``). Abandoned temporary
    folders of earlier, killed runs next to ``path`` are removed first
    (:func:`clean_stale_temporaries`).

    Raises:
        ExportError: ``path`` is not replaceable, or a rename failed.
    """
    target = Path(path).absolute()
    _check_replaceable(target, is_earlier)
    tmp = _temp_sibling(target, "tmp")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        clean_stale_temporaries(target.parent)
        os.mkdir(tmp)  # mode 0o777 & ~umask; tempfile.mkdtemp would give 0o700
    except OSError as exc:
        raise ExportError(f"cannot create results folder next to {target}: {exc}") from exc
    try:
        owner = _claim(tmp)
    except OSError as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        raise ExportError(f"cannot create results folder next to {target}: {exc}") from exc
    try:
        yield tmp
    except BaseException:
        _release(tmp, owner)
        shutil.rmtree(tmp, ignore_errors=True)
        raise

    # A detached process may still draw the visuals of the folder being replaced: let it finish
    # (it writes through a descriptor of that folder, but the folder must not be deleted under it)
    if not wait_for_visuals(target):
        _release(tmp, owner)
        shutil.rmtree(tmp, ignore_errors=True)
        raise ExportError(
            f"cannot replace {target}: the visuals of its previous run are still being drawn "
            f"after {VISUALS_WAIT:g} s (see its {VISUALS_PENDING}); try again later"
        )
    old: Path | None = None
    try:
        if target.exists():
            old = _temp_sibling(target, "old")
            os.rename(target, old)
        os.rename(tmp, target)
    except OSError as exc:
        if old is not None and old.exists() and not target.exists():
            os.rename(old, target)
        _release(tmp, owner)
        shutil.rmtree(tmp, ignore_errors=True)
        raise ExportError(f"cannot move the new results into {target}: {exc}") from exc
    # the owner file came along (so the folder was claimed up to the rename); it goes now
    _release(target, owner)
    if old is not None:
        # a run that swapped its folder in between the wait above and the rename (two runs
        # into one folder at once) may have started drawing into it: deleted once done
        wait_for_visuals(old)
        shutil.rmtree(old, ignore_errors=True)
