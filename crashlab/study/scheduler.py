"""Checking a ``--scheduler`` address before Dask is given it; the local cluster's settings.

``distributed.Client`` trusts whatever answers at the address: a web server (which waits for
a request) hangs it, and an SSH server's banner read as a Dask message length asks for
exbibytes ("MemoryError 2.82 EiB"). :func:`check_address` refuses an unknown scheme, then,
for ``tcp://``, connects with a real timeout and reads the first message a Dask scheduler
sends on every new connection (its handshake: an 8-byte length, then that many bytes
starting with a frame count), refusing anything that does not look like one.
"""

from __future__ import annotations

import logging
import os
import socket
import struct
import time
from typing import Any
from urllib.parse import urlsplit

from crashlab.errors import InputError

SCHEMES = ("tcp", "tls", "ws", "wss", "ucx", "inproc")
"""Dask's comm schemes; an address without one is tcp (Dask's default)."""
CONNECT_TIMEOUT = 10.0  # [s] to connect and to receive the scheduler's handshake
_MAX_HANDSHAKE = 1_000_000  # [bytes]: a Dask handshake is a few hundred bytes
_MAX_FRAMES = 1000


class _Closed(Exception):
    """The peer closed the connection before a whole message arrived."""


def _fail(address: str, problem: str) -> InputError:
    return InputError(problem, file=f"--scheduler {address}")


def split_address(address: str) -> tuple[str, str, int | None]:
    """(scheme, host, port) of a scheduler address; InputError on an unknown scheme."""
    text = address.strip()
    if "://" not in text:
        text = f"tcp://{text}"
    parts = urlsplit(text)
    scheme = parts.scheme.lower()
    if scheme not in SCHEMES:
        raise _fail(
            address,
            f"unknown scheme '{scheme}://'; expected {', '.join(s + '://' for s in SCHEMES)} "
            "(e.g. tcp://host:8786), or 'serial'",
        )
    try:
        port = parts.port
    except ValueError:
        raise _fail(address, "the port is not a number from 0 to 65535") from None
    return scheme, parts.hostname or "", port


def _recv_exactly(sock: socket.socket, n: int, deadline: float) -> bytes:
    data = bytearray()
    while len(data) < n:
        sock.settimeout(max(0.01, deadline - time.monotonic()))
        chunk = sock.recv(min(65536, n - len(data)))
        if not chunk:
            raise _Closed
        data += chunk
    return bytes(data)


def check_address(address: str, timeout: float = CONNECT_TIMEOUT) -> None:
    """Raise InputError unless ``address`` answers like a Dask scheduler within ``timeout``."""
    scheme, host, port = split_address(address)
    if scheme in ("tls", "wss") and not _tls_configured():
        raise _fail(
            address,
            f"{scheme}:// needs Dask's TLS settings (distributed.comm.tls.ca-file and "
            "distributed.comm.tls.client.cert/key in the Dask configuration), and none are set",
        )
    if scheme != "tcp":
        return  # TLS, websockets, UCX: left to Dask (and its own timeout)
    if not host or port is None:
        raise _fail(address, "expected host:port, e.g. tcp://127.0.0.1:8786")
    deadline = time.monotonic() + timeout
    try:
        with socket.create_connection((host, port), timeout=timeout) as sock:
            head = _recv_exactly(sock, 8, deadline)
            (length,) = struct.unpack("<Q", head)
            if not 8 <= length <= _MAX_HANDSHAKE:
                raise _fail(address, "answered, but not as a Dask scheduler does; is it one?")
            body = _recv_exactly(sock, length, deadline)
            (frames,) = struct.unpack("<Q", body[:8])
            if not 1 <= frames <= _MAX_FRAMES:
                raise _fail(address, "answered, but not as a Dask scheduler does; is it one?")
    except TimeoutError:
        raise _fail(
            address,
            f"no Dask scheduler answered within {timeout:g} s (something listens there but "
            "says nothing, like a web server; is the port right?)",
        ) from None
    except _Closed:
        raise _fail(address, "closed the connection without a Dask handshake; is it one?") from None
    except OSError as exc:
        raise _fail(address, f"cannot connect: {exc.strerror or type(exc).__name__}") from None


def _tls_configured() -> bool:
    """Whether the Dask configuration gives a client TLS context (a CA file at least)."""
    import dask.config

    return bool(dask.config.get("distributed.comm.tls.ca-file", None))


def cluster_failed(exc: Exception, n_workers: int | None) -> str:
    """Why the local Dask cluster did not start, with the file descriptor limit (the usual
    cause: each worker process takes dozens, ``ulimit -n`` may allow fewer)."""
    text = f"cannot start a local Dask cluster of {n_workers or os.cpu_count() or 1} workers: "
    text += f"{type(exc).__name__}: {str(exc)[:200]}"
    try:
        import resource

        soft, _ = resource.getrlimit(resource.RLIMIT_NOFILE)
    except (ImportError, OSError, ValueError):
        return text
    if soft != resource.RLIM_INFINITY and soft < _FDS_WANTED:
        text += (
            f"; this process may open only {soft} files (ulimit -n), a local cluster wants "
            f"about {_FDS_WANTED}: raise the limit, or run with --scheduler serial"
        )
    return text


_FDS_WANTED = 256  # file descriptors for a local cluster of a few workers (pipes, sockets)


def raise_fd_limit() -> None:
    """Raise the soft limit on open files to the hard one (as a shell's ``ulimit -n``
    would allow): a local cluster opens sockets and pipes per worker."""
    try:
        import resource

        soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
        if soft != resource.RLIM_INFINITY and (hard == resource.RLIM_INFINITY or soft < hard):
            resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 1 << 16), hard))
    except (ImportError, OSError, ValueError):
        pass  # not POSIX, or not allowed: the cluster reports what fails


# Dask's periodic bookkeeping in a local cluster, slowed: none of it is needed for runs that
# take a fraction of a second each and report through their results. Measured idle, 2 workers
# (05:56 UTC, load 8.5): the client process (it hosts the scheduler and the nannies) used 33 ms
# of CPU a second and each worker 22 ms/s by default, 7.0 and 2.8 ms/s with these: 8% of a
# core given back to the runs.
QUIET_CLUSTER = {
    "distributed.worker.profile.enabled": False,  # the tasks' sampling profiler (dashboard)
    "distributed.admin.tick.interval": "1s",  # the event-loop watchdog, 20 ms by default
    "distributed.admin.system-monitor.interval": "5s",  # CPU and memory gauges (dashboard)
    # each nanny's check of its worker's memory against the limit, 100 ms by default: a run
    # that fills the memory is stopped up to a second later
    "distributed.worker.memory.monitor-interval": "1s",
    # glibc's own malloc tuning in the workers, as in a plain process (and `crashlab run`):
    # Dask's nannies set MALLOC_TRIM_THRESHOLD_=65536 for their workers, which gives freed
    # heap back to the OS at every 64 kB and fixes the mmap threshold, so a run's arrays are
    # mapped and page-faulted in afresh each time: 5x the page faults and 26 ms more system
    # CPU a headrest_design run (40 against 14 ms, one worker, 10:40 UTC, load 4.4-4.9).
    # None leaves the variable out (a value the caller's environment sets is kept)
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
}


def local_cluster(n_workers: int, silence_logs: int = logging.CRITICAL) -> Any:
    """A local Dask cluster of ``n_workers`` processes with one thread each, without a
    dashboard, its bookkeeping slowed (:data:`QUIET_CLUSTER`; the nannies pass the settings
    on to their workers)."""
    import dask.config
    from distributed import LocalCluster

    with dask.config.set(QUIET_CLUSTER):
        return LocalCluster(
            n_workers=n_workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=silence_logs,
        )
