"""Where studies and optimisations run their work: this process, local processes or Dask.

:func:`run_unordered` hands items to one of three executors and yields results as
they finish; :func:`executor_map` gives the same executors as a ``map``-like
callable (``scipy.optimize.differential_evolution(workers=...)`` wants one).
Results never depend on the executor: callers put them back in input order.

Stopping. Ctrl-C (SIGINT) raises ``KeyboardInterrupt`` in the main process; inside
:func:`stop_signals` a SIGTERM (what batch schedulers such as SLURM and Kubernetes
send) raises :class:`Terminated`, a ``KeyboardInterrupt`` too, so both take the
same path: pending work is cancelled, the local workers are stopped at once and
the caller keeps what finished. Workers ignore SIGINT (the parent decides) and,
on Linux, are killed by the kernel if the parent dies without cleaning up (a
SIGKILL), so no worker outlives the command.

Progress: :func:`progress_bar` is the one tqdm bar of ``compare`` and ``optimize``.
"""

from __future__ import annotations

import contextlib
import itertools
import math
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterable, Iterator, Sized

from shapemotion._dask_greeting import greeting_fault
from shapemotion._progress import progress_bar
from shapemotion.errors import InputError

__all__ = [
    "CONNECT_TIMEOUT_S",
    "MissingExtraError",
    "Terminated",
    "check_workers",
    "dask_client",
    "executor_map",
    "is_serial",
    "progress_bar",
    "run_unordered",
    "signal_of",
    "stop_signals",
]

#: Seconds to wait for a Dask scheduler before giving up on its address.
CONNECT_TIMEOUT_S = 10


class MissingExtraError(ImportError, InputError):
    """An optional dependency is missing (an input error: the CLI reports it in one line)."""


class Terminated(KeyboardInterrupt):
    """A stop signal other than Ctrl-C (SIGTERM) arrived; ``signum`` says which.

    A ``KeyboardInterrupt`` so that every ``except KeyboardInterrupt`` that keeps
    finished work on Ctrl-C does the same for SIGTERM.
    """

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)


def signal_of(exc: KeyboardInterrupt) -> int:
    """The signal number behind an interruption: SIGINT for a plain Ctrl-C."""
    return getattr(exc, "signum", int(signal.SIGINT))


class _StopGuard:
    """State of :func:`stop_signals`: the first stop signal, and whether to defer it."""

    def __init__(self):
        self.signum: int | None = None
        self._defer = 0

    def _handler(self, signum, _frame):
        first = self.signum is None
        if first:
            self.signum = int(signum)
        if first and not self._defer:
            raise Terminated(signum)
        # A second signal, or one while outputs are written: noted, the work is stopping.

    @contextlib.contextmanager
    def deferred(self) -> Iterator[None]:
        """Inside, a SIGTERM is only recorded (``signum``), so writing outputs completes."""
        self._defer += 1
        try:
            yield
        finally:
            self._defer -= 1


@contextlib.contextmanager
def stop_signals() -> Iterator[_StopGuard]:
    """Turn SIGTERM into :class:`Terminated` in this (main) thread while inside.

    Yields a guard whose ``signum`` is the first stop signal seen (None: none)
    and whose ``deferred()`` block records a signal without raising. Outside the
    main thread (where Python cannot set handlers) this does nothing.
    """
    guard = _StopGuard()
    if threading.current_thread() is not threading.main_thread():
        yield guard
        return
    old = signal.signal(signal.SIGTERM, guard._handler)
    try:
        yield guard
    finally:
        signal.signal(signal.SIGTERM, old)


def check_workers(workers, default: int | None = None) -> int:
    """A worker count: an int >= 1; None gives ``default`` (else every core).

    Raises
    ------
    ValueError
        Naming ``--workers`` and the value.
    """
    if workers is None:
        return default if default is not None else (os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError(f"workers: must be an integer >= 1, got {workers!r}")
    return workers


# ------------------------------------------------------------------------------ progress


# ------------------------------------------------------------------------ local processes

#: Modules a run needs loaded: imported once before fork, or by the forkserver. (The
#: callers' own modules, study and optimize, come with the pickled task: this layer
#: sits below them.)
_PRELOAD = (
    "pymunk",
    "shapely",
    "shapemotion.pipeline",
    "shapemotion.sim",
    "shapemotion.measure",
    "shapemotion.report",
)


def _preload() -> None:
    import importlib

    for name in _PRELOAD:
        with contextlib.suppress(ImportError):
            importlib.import_module(name)


def _mp_context():
    """fork when it is safe (one thread), else forkserver, else spawn.

    fork starts a worker in milliseconds with the parent's imports; it is not
    safe in a process that runs other threads (a Dask client, a progress bar),
    so those get the forkserver, which imports the modules once.
    """
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and sys.platform != "darwin" and threading.active_count() == 1:
        _preload()
        return multiprocessing.get_context("fork")
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(list(_PRELOAD))
        return ctx
    return multiprocessing.get_context("spawn")


_SHARED = None


def _die_with_parent() -> None:
    """Linux: have the kernel SIGKILL this worker when its parent dies (even by SIGKILL)."""
    if not sys.platform.startswith("linux"):
        return
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signal.SIGKILL))  # 1 = PR_SET_PDEATHSIG
        if os.getppid() == 1:  # the parent died before prctl took effect
            os._exit(1)


def _init_worker(shared) -> None:
    """Pool initializer: leave Ctrl-C to the parent, default SIGTERM, keep ``shared``."""
    global _SHARED
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # fork copies the parent's SIGTERM handler (stop_signals); a worker just stops.
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with_parent()
    _preload()
    _SHARED = shared


def _call_shared(func, item):
    return func(_SHARED, item)


def _pool(workers: int, shared=None):
    from concurrent.futures import ProcessPoolExecutor

    return ProcessPoolExecutor(
        max_workers=workers, mp_context=_mp_context(), initializer=_init_worker, initargs=(shared,)
    )


def _abandon(executor) -> None:
    """Cancel what has not started and stop the workers at once."""
    if hasattr(executor, "terminate_workers"):  # Python >= 3.14
        executor.terminate_workers()
        return
    # Before 3.14 there is no public way; shutdown() forgets the processes, so take
    # the pool's live dict of them (and its manager thread) first. Under forkserver the
    # manager spawns workers on demand, and may add one after we looked: look again
    # once it has stopped.
    live = getattr(executor, "_processes", None)
    live = live if live is not None else {}
    manager = getattr(executor, "_executor_manager_thread", None)
    executor.shutdown(wait=False, cancel_futures=True)
    stopped: set[int] = set()
    for _ in range(3):
        procs = [p for pid, p in list(live.items()) if pid not in stopped]
        if not procs:
            break
        _stop_processes(procs)
        stopped.update(p.pid for p in procs)
        if manager is not None:
            manager.join(timeout=5)


def _stop_processes(procs) -> None:
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(timeout=5)
        if p.is_alive():
            p.kill()
            p.join(timeout=5)


# ----------------------------------------------------------------------------------- Dask


def _one_line(text) -> str:
    return " ".join(str(text).split()) or type(text).__name__


def _import_distributed():
    try:
        import distributed
    except ImportError as exc:
        raise MissingExtraError(
            "dask: needs the 'distributed' package: pip install 'shapemotion[dask]'"
        ) from exc
    return distributed


async def _probe(address: str, timeout: float) -> None:
    from distributed.comm import connect
    from distributed.security import Security

    args = Security().get_connection_args("client")  # TLS settings from the Dask config
    comm = await connect(address, timeout=timeout, **args)
    await comm.close()


def _connect(distributed, address: str):
    """A Client for ``address``, or an InputError within the connect timeout.

    A ``tcp://`` address is first checked on a raw socket (``_dask_greeting``);
    then a bare Dask connection is made, under the same overall deadline. The bare
    connection also keeps a Client whose constructor fails (an unknown scheme, a
    missing port) from being left half-made: its ``__del__`` later blocks for 20 s
    and prints "Exception ignored in Client.__del__" with a traceback.
    """
    import asyncio
    import time

    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port

    deadline = time.monotonic() + CONNECT_TIMEOUT_S
    try:
        scheme, loc = parse_address(address, strict=True)
        host, port = parse_host_port(loc) if scheme in ("tcp", "tls") else (None, None)
        if port is not None and not 1 <= int(port) <= 65535:
            raise ValueError(f"port {port} is not in 1..65535")
        try:
            asyncio.get_running_loop()
            in_loop = True
        except RuntimeError:  # no loop in this thread (the CLI): probe first
            in_loop = False
        if not in_loop:
            fault = (
                greeting_fault(address, host, int(port), deadline, CONNECT_TIMEOUT_S)
                if scheme == "tcp"
                else None
            )
            if fault is not None:
                raise InputError(f"dask: {address!r} is not a Dask scheduler: {fault}")
            left = deadline - time.monotonic()
            asyncio.run(asyncio.wait_for(_probe(address, left), max(left, 0.0)))
    except InputError:
        raise
    except (ValueError, TypeError) as exc:
        raise InputError(
            f"dask: not a usable scheduler address: {address!r}: "
            f"{_one_line(exc)} (expected e.g. tcp://127.0.0.1:8786)"
        ) from None
    except (OSError, TimeoutError) as exc:
        raise InputError(
            f"dask: cannot connect to {address!r} within {CONNECT_TIMEOUT_S} s: "
            f"{_one_line(exc) if str(exc) else 'no Dask handshake in time'}"
        ) from None
    left = max(deadline - time.monotonic(), 1.0)
    try:
        client = distributed.Client(address, set_as_default=False, timeout=f"{left:.3f}s")
    except (OSError, TimeoutError, ValueError) as exc:  # the scheduler went away meanwhile
        raise InputError(
            f"dask: cannot connect to {address!r} within {CONNECT_TIMEOUT_S} s: {_one_line(exc)}"
        ) from None
    return client


@contextlib.contextmanager
def dask_client(dask) -> Iterator:
    """A ``distributed.Client`` for an address string (closed on exit) or the Client given.

    Raises
    ------
    MissingExtraError
        Without the ``distributed`` package.
    InputError
        A malformed or unreachable address (within :data:`CONNECT_TIMEOUT_S`).
    TypeError
        ``dask`` is neither a string nor a Client.
    """
    distributed = _import_distributed()
    if isinstance(dask, distributed.Client):
        yield dask
        return
    if not isinstance(dask, str):
        raise TypeError(f"dask: expected an address string or a distributed.Client, got {dask!r}")
    client = _connect(distributed, dask)
    try:
        yield client
    finally:
        client.close()


def _dask_unordered(func, shared, items, dask, window) -> Iterator[tuple[int, object]]:
    distributed = _import_distributed()
    with dask_client(dask) as client:
        ref = client.scatter(shared, broadcast=True, hash=False)
        source = enumerate(items)
        pending: dict = {}  # future key -> (index, future)

        def submit(n):
            futures = []
            for i, item in itertools.islice(source, n):
                fut = client.submit(func, ref, item, pure=False)
                pending[fut.key] = (i, fut)
                futures.append(fut)
            return futures

        try:
            # The loop is the client's: as_completed would otherwise look for a
            # default client, and ours is not one (set_as_default=False).
            done = distributed.as_completed(submit(window), loop=client.loop)
            for fut in done:
                i, _ = pending.pop(fut.key)
                result = fut.result()
                for more in submit(1 if window is not None else 0):
                    done.add(more)
                yield i, result
        except BaseException:
            client.cancel([f for _, f in pending.values()])
            raise


def _pool_unordered(func, shared, items, workers, window) -> Iterator[tuple[int, object]]:
    from concurrent.futures import FIRST_COMPLETED, wait

    source = enumerate(items)
    with _pool(workers, shared) as ex:
        futures: dict = {}

        def top_up():
            room = None if window is None else window - len(futures)
            for i, item in itertools.islice(source, room):
                futures[ex.submit(_call_shared, func, item)] = i

        try:
            top_up()
            while futures:
                done, _ = wait(futures, return_when=FIRST_COMPLETED)
                for fut in sorted(done, key=futures.__getitem__):
                    yield futures.pop(fut), fut.result()
                top_up()
        except BaseException:  # Ctrl-C, SIGTERM, an error, or the caller closing us
            _abandon(ex)
            raise


def run_unordered(
    func: Callable,
    items: Iterable,
    *,
    shared=None,
    workers: int = 1,
    dask=None,
    window: int | None = None,
) -> Iterator[tuple[int, object]]:
    """Yield ``(index, func(shared, item))`` for every item as it finishes.

    ``workers`` 1 runs in this process, in order; more starts that many local
    processes (``shared`` is sent to each once, by the pool initializer); ``dask``
    (an address or a Client) runs on a cluster (``shared`` scattered once to every
    worker). ``func`` must be a module-level function unless ``workers`` is 1.
    ``window``: at most that many items are submitted and unfinished at once, and
    ``items`` (any iterable, read lazily) are submitted as earlier ones finish, on one
    pool or one scatter for the whole run; None submits every item at once.

    Close the generator (``contextlib.closing``) when stopping early: that
    cancels the pending items and stops the workers. An exception in ``func``
    (or Ctrl-C, or :class:`Terminated`) does the same and propagates.

    Examples
    --------
    >>> def scaled(k, x):
    ...     return k * x
    >>> sorted(run_unordered(scaled, [1, 2, 3], shared=10))
    [(0, 10), (1, 20), (2, 30)]
    """
    if window is not None and (isinstance(window, bool) or not isinstance(window, int)):
        raise InputError(f"window: must be an integer >= 1, got {window!r}")
    if window is not None and window < 1:
        raise InputError(f"window: must be an integer >= 1, got {window!r}")
    if isinstance(items, Sized):
        if not len(items):
            return
        workers = min(workers, len(items))
    if dask is not None:
        yield from _dask_unordered(func, shared, items, dask, window)
    elif workers == 1:
        for i, item in enumerate(items):
            yield i, func(shared, item)
    else:
        yield from _pool_unordered(func, shared, items, workers, window)


def _serial_map(func, iterable) -> list:
    return [func(x) for x in iterable]


@contextlib.contextmanager
def executor_map(workers: int | None = None, dask=None) -> Iterator[Callable]:
    """A ``map``-like callable ``f(func, iterable) -> list`` on local processes or Dask.

    Results come in input order whatever the executor. The processes (or the
    Dask connection) live as long as the ``with`` block, so repeated calls (the
    generations of ``scipy.optimize.differential_evolution(workers=f)``) pay
    the start-up once. ``func`` and the items must be picklable (module-level
    functions) unless ``workers=1`` (:func:`is_serial` tells that map apart).

    Examples
    --------
    >>> with executor_map(workers=2) as pmap:  # doctest: +SKIP
    ...     pmap(abs, [-1, 2, -3])
    [1, 2, 3]
    """
    if dask is not None:
        if workers is not None:
            raise InputError("workers: not used with --dask (the cluster has its own workers)")
        with dask_client(dask) as client:

            def dask_map(func, iterable):
                futures = client.map(func, list(iterable), pure=False)
                try:
                    return client.gather(futures)
                except BaseException:
                    client.cancel(futures)
                    raise

            yield dask_map
        return
    n = check_workers(workers)
    if n == 1:
        yield _serial_map
        return

    def pool_map(func, iterable):
        items = list(iterable)
        chunk = max(1, math.ceil(len(items) / (4 * n)))
        return list(ex.map(func, items, chunksize=chunk))

    with _pool(n) as ex:
        try:
            # Start the workers now: a fork pool must fork before this process starts
            # threads (a progress bar), and fork pools start every worker on the first task.
            ex.submit(int).result()
            yield pool_map
        except BaseException:
            _abandon(ex)
            raise


def is_serial(mapper) -> bool:
    """True for the in-process map of :func:`executor_map` (``workers=1``)."""
    return mapper is _serial_map
