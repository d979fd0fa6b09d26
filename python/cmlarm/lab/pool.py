"""The engine that runs the lab's tasks (a sweep's cells, the parts of ``reproduce`` and ``compare``): Dask ``distributed``, a local cluster of worker processes by default, a
running scheduler when given its address; or, with no workers, this process, one task after the other.

Nothing here queues, retries or schedules: Dask does (a task lost with its worker is run again on another,
up to ``distributed.scheduler.allowed-failures`` times). A task is ``fn(*args)`` with ``fn`` importable
on the workers (a cluster's workers need cmlarm installed, the same version: :func:`.sweep.cells.execute`
reports its code version, and a sweep refuses a record of other code).
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import re
import signal
import socket
import threading
from typing import Any, Callable, Iterator, Optional, Sequence, Tuple

#: Seconds to wait for a scheduler to answer before the error.
CONNECT_TIMEOUT = 10.0
INSTALL_HINT = "pip install 'cmlarm[sweep]' (or --workers 0: this process, one cell after the other, no Dask)"


def distributed():
    """Dask's distributed module, or ValueError with the install hint."""
    try:
        import distributed as dd
    except ImportError:
        raise ValueError(f"workers: running on workers needs Dask distributed: {INSTALL_HINT}") from None
    return dd


def default_workers() -> int:
    return max(1, os.cpu_count() or 1)


def _check_address(address: str, timeout: float) -> None:
    """A scheduler address, checked: its form, and for tcp:// (or HOST:PORT) that something accepts a
    connection there within `timeout` seconds; ValueError naming the address otherwise."""
    match = re.match(r"^(?:(tcp|tls|inproc|ucx|ws|wss)://)?(\[[^\]]+\]|[^\s:/\[\]]+):(\d+)$", address)
    if not match and not address.startswith("inproc://"):
        raise ValueError(f"scheduler: {address!r} is not a scheduler address; give tcp://HOST:PORT (or HOST:PORT)")
    if not match or match.group(1) not in (None, "tcp"):
        raise ValueError(f"scheduler: {address!r}: only tcp:// schedulers are supported (tls, ws, ucx and inproc "
                         "need settings of their own); give tcp://HOST:PORT (or HOST:PORT)")
    if match:
        host, port = match.group(2).strip("[]"), int(match.group(3))
        try:
            socket.create_connection((host, port), timeout=timeout).close()
            asyncio.run(_handshake(address, timeout))  # a Dask peer, not just an open port
        except Exception as err:
            reason = "no answer" if isinstance(err, (socket.timeout, asyncio.TimeoutError)) else \
                (getattr(err, "strerror", None) or f"{type(err).__name__}: {str(err)[:200]}")
            raise ValueError(f"scheduler: no Dask scheduler answers at {address} ({reason}; waited at most "
                             f"{timeout:g} s)") from None


async def _handshake(address: str, timeout: float) -> None:
    """Dask's own handshake with the peer at `address` (an error if it is none)."""
    from distributed.comm import connect

    comm = await asyncio.wait_for(connect(address if "://" in address else "tcp://" + address, timeout=timeout),
                                  timeout)
    await comm.close()


def local_cluster(workers: int):
    """A LocalCluster of `workers` processes of one thread each, no dashboard. Its workers keep glibc's own
    malloc trim threshold: Dask's nannies set MALLOC_TRIM_THRESHOLD_=65536 (to hand freed memory back to the
    system), which also fixes the mmap threshold, so that every large temporary of the C++ core is mapped and
    unmapped anew (page faults: a reach cell took 17 % more CPU time in such a worker than in this process)."""
    import dask

    dd = distributed()
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}), _no_ctrl_c():
        return dd.LocalCluster(n_workers=workers, processes=True, threads_per_worker=1, dashboard_address=":0",
                               scheduler_kwargs={"dashboard": False}, silence_logs=logging.ERROR)


@contextlib.contextmanager
def _no_ctrl_c():
    """SIGINT ignored while the workers are spawned (they inherit it): Ctrl-C reaches the process group, and
    the sweep's own process, not each worker, stops the cluster (no traceback from every worker)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def open_client(workers: Optional[int] = None, scheduler: Optional[str] = None,
                timeout: float = CONNECT_TIMEOUT) -> Iterator[Any]:
    """A Dask client: connected to the scheduler at `scheduler` (ValueError naming the address when none
    answers within `timeout` seconds), or to a new LocalCluster of `workers` processes of one thread each,
    closed on leaving."""
    dd = distributed()
    cluster = None
    if scheduler:
        _check_address(scheduler, timeout)
        try:
            client = dd.Client(scheduler, timeout=timeout, set_as_default=False)
        except Exception as err:  # an answer, but no scheduler's (or none in time)
            raise ValueError(f"scheduler: no Dask scheduler answers at {scheduler} within {timeout:g} s "
                             f"({type(err).__name__}: {str(err)[:200]})") from None
    else:
        n = default_workers() if workers is None else int(workers)
        if n < 1:
            raise ValueError(f"workers: is {n}; a local cluster needs at least 1 worker")
        cluster = local_cluster(n)
        client = dd.Client(cluster, set_as_default=False)
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


Outcome = Tuple[int, bool, Any]  # (task index, finished without error, its value or its exception)


def outcomes(client, fn: Callable, tasks: Sequence[tuple], keys: Optional[Sequence[str]] = None) -> Iterator[Outcome]:
    """Submits fn(*task) for every task and yields each outcome as it finishes (Dask's as_completed); a
    task's result is released once yielded. `keys`: the Dask key of each task (a content key: the same
    task submitted twice is computed once)."""
    dd = distributed()
    futures = {}
    for i, task in enumerate(tasks):
        extra = {"key": keys[i]} if keys is not None else {}
        futures[client.submit(fn, *task, pure=False, **extra)] = i
    for future, value in dd.as_completed(list(futures), with_results=True, raise_errors=False, loop=client.loop):
        i = futures.pop(future)
        yield i, future.status != "error", value
        future.release()


def serial_outcomes(fn: Callable, tasks: Sequence[tuple]) -> Iterator[Outcome]:
    """The same outcomes, here, one task after the other (an error is the outcome, not raised)."""
    for i, task in enumerate(tasks):
        try:
            yield i, True, fn(*task)
        except Exception as err:
            yield i, False, err


def fan_out(fn: Callable, tasks: Sequence[tuple], workers: Optional[int] = None, scheduler: Optional[str] = None,
            timeout: float = CONNECT_TIMEOUT, label: str = "tasks", show_progress: bool = False) -> list:
    """fn(*task) of every task, in the tasks' order: here, one after the other, when neither `workers` nor
    `scheduler` is given (or workers is 0); else on Dask's workers (a bar of the tasks done with
    `show_progress`). The first error is raised."""
    if not scheduler and not workers:
        return [fn(*task) for task in tasks]
    from ..io.progress import progress

    results: list = [None] * len(tasks)
    with open_client(workers, scheduler, timeout) as client:
        for i, ok, value in progress(outcomes(client, fn, tasks), label, enabled=show_progress, total=len(tasks)):
            if not ok:
                raise value
            results[i] = value
    return results
