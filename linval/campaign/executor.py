"""Running a campaign's cases: a local process pool, or a Dask cluster; resume and isolation.

:func:`run_campaign` is the whole of ``linval run``: it prepares the results directory (refusing
to overwrite results unless asked), skips cases already recorded, streams every finished case
to disk as it arrives, and compacts ``summary.parquet`` at the end.

Executors yield one record per case, in completion order, and the caller writes it to disk at
once; histories go straight from the workers to disk, so the parent holds only the case list
and memory stays flat however many cases there are.

* :class:`LocalExecutor` — worker processes started by a ``forkserver`` (POSIX; so they never
  inherit the parent's threads, and start in milliseconds once the runner module is preloaded),
  each running one case at a time and keeping its cache (JSBSim sessions, linear models) across
  cases. Cases of an aircraft and condition a worker has already prepared go to that worker. A
  worker that dies inside a case (``os._exit``, a segfault in native code) is replaced, and that
  case alone is recorded as failed with the exit status.
* :class:`DaskExecutor` — ``dask.distributed`` (an optional extra, imported only when used);
  ``address="local"`` starts a :class:`~distributed.LocalCluster`. At most two cases per worker
  thread are submitted at a time.
"""

from __future__ import annotations

import collections
import contextlib
import errno
import itertools
import math
import multiprocessing
import os
import shutil
import signal
import sys
import time
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from multiprocessing.connection import wait as mp_wait
from pathlib import Path
from typing import Any

from linval.campaign.progress import Progress
from linval.campaign.spec import Campaign, canonical_json
from linval.campaign.store import ROWS_PER_GROUP, ResultStore, build_manifest, manifest_conflicts
from linval.campaign.worker import execute_case, resolve_runner
from linval.errors import ConfigError, LinvalError

Task = tuple[str, Mapping[str, Any]]


def default_workers() -> int:
    """Cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def _mp_context(runner: str | None = None):
    if sys.platform == "win32" or "forkserver" not in multiprocessing.get_all_start_methods():
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    # Import the worker side (and the runner's module: jsbsim, control, ...) once in the fork
    # server, so that each worker, including those restarted after a crash, starts in
    # milliseconds. This only takes effect when the fork server starts (first pool).
    preload = ["linval.campaign.worker", "linval.campaign.store"]  # store: pyarrow, 0.15 s
    if runner:
        preload.append(runner.partition(":")[0])
        if runner.startswith("linval."):
            # linval's own runner imports the JSBSim side lazily and scans the aircraft on
            # first use: 0.15 s of every worker's first case, warmed here once instead
            preload.append("linval.campaign._warm")
    ctx.set_forkserver_preload(preload)
    return ctx


#: Thread pools of numerical libraries, limited to one thread per worker process: N workers
#: each running an OpenBLAS pool as large as the machine oversubscribe it (measured on 2
#: shared cores, 16 A4/c172p cases on 2 workers: 13.8-15.3 s with default BLAS threads,
#: 3.4-5.5 s with one thread each).
SINGLE_THREAD_ENV = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


@contextlib.contextmanager
def _single_threaded_children() -> Iterator[None]:
    """Start child processes (and the fork server) with one-thread BLAS, unless the user has
    chosen otherwise; the parent's environment is restored afterwards."""
    added = [k for k in SINGLE_THREAD_ENV if k not in os.environ]
    for k in added:
        os.environ[k] = "1"
    try:
        yield
    finally:
        for k in added:
            os.environ.pop(k, None)


#: Aircraft the fork server warms (linval.campaign._warm), comma-separated; set while it starts.
WARM_AIRCRAFT_ENV = "LINVAL_WARM_AIRCRAFT"


@contextlib.contextmanager
def _warm_aircraft(names: Iterable[str]) -> Iterator[None]:
    old = os.environ.get(WARM_AIRCRAFT_ENV)
    os.environ[WARM_AIRCRAFT_ENV] = ",".join(names)
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(WARM_AIRCRAFT_ENV, None)
        else:
            os.environ[WARM_AIRCRAFT_ENV] = old


def _init_worker() -> None:
    # Ctrl-C goes to the whole process group: let the parent stop the run, not kill workers
    # mid-case (which would look like a crash).
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    os.environ.setdefault("JSBSIM_DEBUG", "0")


def affinity_key(case: Mapping[str, Any]) -> str:
    """Cases with the same key share a worker's warm cache (session, trim, linear model)."""
    return canonical_json([case.get("aircraft"), case.get("condition"), case.get("dt")])


def _aircraft_path_env() -> str | None:
    from linval.paths import AIRCRAFT_PATH_ENV

    return os.environ.get(AIRCRAFT_PATH_ENV)


def _worker_main(
    conn,
    runner: str,
    histories_dir: str | None,
    aircraft_path: str | None = None,
    umask: int | None = None,
) -> None:
    """A local worker: run the cases it is sent, one at a time, until told to stop."""
    _init_worker()
    from linval.paths import AIRCRAFT_PATH_ENV

    if umask is not None:  # the fork server's umask is that of the first run in the process
        os.umask(umask)
    # the fork server keeps the environment of the first pool: the parent's path of now
    if aircraft_path:
        os.environ[AIRCRAFT_PATH_ENV] = aircraft_path
    else:
        os.environ.pop(AIRCRAFT_PATH_ENV, None)
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):  # the parent is gone
            return
        if msg is None:
            return
        rec = execute_case(msg[0], msg[1], runner, histories_dir)
        try:
            conn.send(rec)
        except OSError:  # the parent was killed while this case ran: nothing to report to
            return


def _describe_exit(code: int | None) -> str:
    if code is None:
        return "stopped answering"
    if code < 0:
        try:
            return f"was killed by signal {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with status {code}"


#: Least number of pending cases of a condition another worker is prepared for that makes an
#: idle worker prepare it too. Preparing (trim, linearise, fit the engine) costs 0.4-1.5 s and
#: a case 0.05-0.3 s (A4, c172p, 2 cores): helping with the last one or two cases does not pay.
STEAL_MIN = 4
#: Cases sent ahead to each local worker: the one it runs and the next.
PIPELINE = 2


class _Slot:
    """One worker process and the case it is running."""

    def __init__(self, ctx, runner: str, histories_dir: str | None):
        self.conn, child = ctx.Pipe(duplex=True)
        from linval.campaign.store import _umask

        self.proc = ctx.Process(
            target=_worker_main,
            args=(child, runner, histories_dir, _aircraft_path_env(), _umask()),
            daemon=True,
        )
        with _single_threaded_children():  # the first start also launches the fork server
            self.proc.start()
        child.close()
        #: cases sent, in order: the first is running (since ``started``), the rest wait in
        #: the pipe (the worker reads one only when it has finished the one before)
        self.queue: collections.deque[Task] = collections.deque()
        self.started = 0.0
        self.warm: set[str] = set()
        #: a send to the worker failed: it is gone (of the case it runs, or killed while idle)
        self.broken = False

    @property
    def task(self) -> Task | None:
        """The case the worker is running, if any."""
        return self.queue[0] if self.queue else None

    def stop(self, kill: bool = False) -> None:
        if kill and self.proc.is_alive():
            self.proc.terminate()
        else:
            with contextlib.suppress(OSError, BrokenPipeError):
                self.conn.send(None)
        self.proc.join(timeout=None if not kill else 5)
        self.conn.close()


class LocalExecutor:
    """Cases on local worker processes, each running one case at a time.

    Each worker keeps its cache across cases, and is preferably given cases of an aircraft and
    condition it has already prepared (affinity), so a trim, a linearisation and an engine fit
    are done about once per condition rather than once per worker. A worker runs one case at
    a time, in the order sent, with the next one waiting in its pipe (:data:`PIPELINE`), so a
    worker that dies (``os._exit``, a crash in native code, the OOM killer) is known to have
    died of the first case it has not answered: that case is recorded as failed with the exit
    status, the one waiting goes back to the queue, a new worker takes the dead one's place,
    and the other cases carry on.

    Parameters
    ----------
    runner : str
        ``"module:function"`` each case is given to.
    workers : int, optional
        Worker processes (default: the cores available).
    histories_dir : str or Path, optional
        Workers write each case's histories there directly.
    """

    def __init__(
        self,
        runner: str,
        workers: int | None = None,
        histories_dir: str | Path | None = None,
        timeout: Callable[[Mapping[str, Any]], float | None] | None = None,
    ):
        self.runner = runner
        self.workers = int(workers or default_workers())
        if self.workers < 1:
            raise LinvalError(f"--workers must be at least 1, got {workers}")
        self.histories_dir = None if histories_dir is None else str(histories_dir)
        self.timeout = timeout
        self.crashes = 0

    def run(self, tasks: Iterable[Task]) -> Iterator[dict[str, Any]]:
        """Yield one record per task, in completion order."""
        groups: dict[str, collections.deque[Task]] = {}
        for task in tasks:
            groups.setdefault(affinity_key(task[1]), collections.deque()).append(task)
        if not groups:
            return
        ctx = _mp_context(self.runner)
        n = min(self.workers, sum(len(g) for g in groups.values()))
        aircraft = sorted(
            {str(t[1].get("aircraft")) for g in groups.values() for t in g if t[1].get("aircraft")}
        )
        with _warm_aircraft(aircraft):  # read by the fork server if this starts it
            slots = [_Slot(ctx, self.runner, self.histories_dir) for _ in range(n)]
        failed = False
        try:
            while True:
                for k, slot in enumerate(slots):
                    if slot.broken and not slot.queue:  # died idle: nothing of it to record
                        slot.stop(kill=True)
                        slots[k] = slot = _Slot(ctx, self.runner, self.histories_dir)
                    self._fill(slot, groups, slots)
                busy = [s for s in slots if s.task is not None]
                if not busy and groups:  # only small groups warm elsewhere: take one anyway
                    self._give(slots[0], groups, slots, steal_min=0)
                    busy = [slots[0]]
                if not busy:
                    return
                ready = mp_wait(
                    [s.conn for s in busy] + [s.proc.sentinel for s in busy],
                    timeout=self._wait_time(busy),
                )
                for k, slot in enumerate(slots):
                    if slot.task is None:
                        continue
                    if slot.conn not in ready and slot.proc.sentinel not in ready:
                        if self._overdue(slot):
                            yield self._timed_out(slot)
                            self._requeue(slot, groups)
                            slots[k] = _Slot(ctx, self.runner, self.histories_dir)
                        continue
                    try:
                        rec = slot.conn.recv()
                    except (EOFError, OSError):  # died inside the case
                        slot.proc.join()
                        yield self._crashed(slot)
                        self._requeue(slot, groups)
                        slot.conn.close()
                        slots[k] = _Slot(ctx, self.runner, self.histories_dir)
                        continue
                    slot.queue.popleft()
                    slot.started = time.perf_counter()  # the next case (sent) starts now
                    self._fill(slot, groups, slots)  # before the parent stores this one
                    yield rec
        except BaseException:
            failed = True
            raise
        finally:
            for slot in slots:
                slot.stop(kill=failed or slot.task is not None)

    def _limit(self, slot: _Slot) -> float | None:
        if self.timeout is None or slot.task is None:
            return None
        return self.timeout(slot.task[1])

    def _wait_time(self, busy: list[_Slot]) -> float | None:
        """Seconds until the first running case reaches its time limit (``None``: no limit)."""
        now = time.perf_counter()
        left = [slot.started + lim - now for slot in busy if (lim := self._limit(slot)) is not None]
        return max(0.0, min(left)) + 0.01 if left else None

    def _overdue(self, slot: _Slot) -> bool:
        lim = self._limit(slot)
        return lim is not None and time.perf_counter() - slot.started >= lim

    def _timed_out(self, slot: _Slot) -> dict[str, Any]:
        """Stop a worker stuck in its case; the case is recorded as ``timeout``."""
        task, lim = slot.task, self._limit(slot)
        assert task is not None and lim is not None
        elapsed = time.perf_counter() - slot.started
        slot.proc.kill()
        slot.proc.join(timeout=10)
        slot.conn.close()
        return {
            "case_id": task[0],
            "status": "timeout",
            "summary": {},
            "histories": None,
            "error": f"timeout: still running after {elapsed:.0f} s (limit {lim:g} s, "
            "campaign.timeout_s or --case-timeout); its worker was stopped and "
            "the other cases carried on",
            "elapsed_s": elapsed,
            "worker": f"local:{slot.proc.pid}",
        }

    @classmethod
    def _fill(
        cls, slot: _Slot, groups: dict[str, collections.deque[Task]], slots: list[_Slot]
    ) -> None:
        """Keep :data:`PIPELINE` cases sent to ``slot``: the worker finds its next case in
        its pipe when it finishes one, without waiting for the parent to wake, read the
        record and answer (1-3 ms a case on 2 busy cores)."""
        while len(slot.queue) < PIPELINE and groups and not slot.broken:
            if not cls._give(slot, groups, slots, STEAL_MIN):
                return

    @staticmethod
    def _requeue(slot: _Slot, groups: dict[str, collections.deque[Task]]) -> None:
        """The cases sent to a worker that was lost behind the one it was running: they
        never started, so they go back to the front of their groups."""
        for task in reversed(list(slot.queue)[1:]):
            groups.setdefault(affinity_key(task[1]), collections.deque()).appendleft(task)
        slot.queue.clear()

    @staticmethod
    def _give(
        slot: _Slot,
        groups: dict[str, collections.deque[Task]],
        slots: list[_Slot],
        steal_min: int = 0,
    ) -> bool:
        """Its own warm group first, then a group no worker has prepared, then (helping
        another worker finish) the largest group, if it has at least ``steal_min`` cases."""
        warm_elsewhere = set().union(*(s.warm for s in slots if s is not slot))
        key = next((k for k in groups if k in slot.warm), None)
        if key is None:
            cold = [k for k in groups if k not in warm_elsewhere]
            key = max(cold or groups, key=lambda k: len(groups[k]))
            if not cold and len(groups[key]) < steal_min:
                return False  # preparing it would cost more than waiting for its worker
        task = groups[key].popleft()
        if not groups[key]:
            del groups[key]
        try:
            slot.conn.send(task)
        except OSError:  # the worker is gone; the loop finds out how (its sentinel)
            groups.setdefault(key, collections.deque()).appendleft(task)
            slot.broken = True
            return False
        if not slot.queue:
            slot.started = time.perf_counter()
        slot.queue.append(task)
        slot.warm.add(key)
        return True

    def _crashed(self, slot: _Slot) -> dict[str, Any]:
        self.crashes += 1
        task = slot.task
        assert task is not None
        code = slot.proc.exitcode
        rec = {
            "case_id": task[0],
            "status": "failed",
            "summary": {},
            "histories": None,
            "error": f"worker process crashed: it {_describe_exit(code)} "
            "while running this case (a crash in native code, os._exit or out "
            "of memory); the other cases were not affected",
            "elapsed_s": time.perf_counter() - slot.started,
            "worker": f"local:{slot.proc.pid}",
        }
        if code == -signal.SIGKILL:
            # SIGKILL comes from outside the case (the out-of-memory killer, an operator):
            # not a result of the case, so a plain --resume runs it again
            rec.update(
                status="interrupted",
                error=f"interrupted: its worker process {_describe_exit(code)} while "
                "running this case (the out-of-memory killer or an operator); "
                "not a result: --resume runs it again",
            )
        return rec


def _need_dask() -> None:
    try:
        import distributed  # noqa: F401
    except ImportError:
        raise LinvalError(
            "--scheduler needs Dask distributed, which is not installed: "
            "pip install 'linval[dask]' (or run without --scheduler to use "
            "the local process pool)"
        ) from None


class InfrastructureError(LinvalError):
    """The machinery running a campaign went away (the Dask scheduler, every worker).

    Finished cases are on disk; cases that were in flight are recorded as ``interrupted`` and
    a plain ``--resume`` runs them. ``linval run`` exits with status 3.
    """

    exit_status = 3


#: Seconds the Dask client may be disconnected from its scheduler before the run is ended
#: (the client tries to reconnect meanwhile).
DASK_LOST_S = 20.0
#: Seconds a Dask cluster may have no worker before the run is ended.
DASK_NO_WORKERS_S = 60.0
#: Timeout of connecting to a Dask scheduler.
DASK_CONNECT_TIMEOUT = "10s"
#: LocalCluster arguments that keep every listening socket on 127.0.0.1.
LOCAL_CLUSTER_LOOPBACK = {
    "dashboard_address": "127.0.0.1:0",
    "worker_dashboard_address": "127.0.0.1:0",
}
#: Seconds between two looks at the Dask cluster's health while waiting for cases.
DASK_POLL_S = 1.0


def check_scheduler_address(address: str) -> None:
    """Refuse what cannot be a Dask scheduler address (before trying to reach it)."""
    import re

    if address == "local":
        return
    if not re.match(r"^(tcp|tls|inproc|ucx|ws|wss)://[^\s/:]+(:\d{1,5})?/?$", address):
        raise LinvalError(
            f"--scheduler {address!r} is not a scheduler address: give "
            "tcp://HOST:PORT (for example tcp://127.0.0.1:8786) or 'local'"
        )


class DaskExecutor:
    """Cases on a Dask distributed cluster (needs ``pip install 'linval[dask]'``).

    Health is watched while cases run: a scheduler unreachable for :data:`DASK_LOST_S` or no
    worker for :data:`DASK_NO_WORKERS_S` ends the run with :class:`InfrastructureError`, after
    recording the cases in flight as ``interrupted``. A case whose worker died (``KilledWorker``)
    is run again alone at the end, so a crashing case cannot take innocent co-scheduled cases
    with it: alone, a case that kills its worker again is recorded as ``failed``.

    Parameters
    ----------
    runner : str
        ``"module:function"`` each case is given to; importable on every worker.
    address : str
        Scheduler address (``tcp://host:8786``), or ``"local"`` for a LocalCluster.
    workers : int, optional
        Worker processes of a LocalCluster (default: the cores available).
    cluster_kwargs : mapping, optional
        Extra arguments for :class:`distributed.LocalCluster` (e.g. ``processes=False``).
    timeout : callable, optional
        ``timeout(case)`` → the case's time limit [s] or ``None``.
    say : callable, optional
        Called with a sentence when something is worth telling (workers gone, ...).
    """

    def __init__(
        self,
        runner: str,
        address: str,
        workers: int | None = None,
        cluster_kwargs: Mapping[str, Any] | None = None,
        timeout: Callable[[Mapping[str, Any]], float | None] | None = None,
        say: Callable[[str], None] | None = None,
    ):
        check_scheduler_address(address)
        self.runner = runner
        self.address = address
        self.workers = int(workers or default_workers())
        self.cluster_kwargs = dict(cluster_kwargs or {})
        self.timeout = timeout
        self.say = say or (lambda text: print(f"linval run: {text}", file=sys.stderr, flush=True))
        self.crashes = 0

    def _connect(self):
        from distributed import Client, LocalCluster

        if self.address == "local":
            kw = {
                "n_workers": self.workers,
                "threads_per_worker": 1,
                "processes": True,
                **self.cluster_kwargs,
            }
            # Everything on the loopback interface. The scheduler's and each worker's HTTP
            # servers listen on every interface by default, even with dashboard_address=None
            # (measured: 0.0.0.0:8787 and a random port), so they are bound explicitly.
            kw.update(LOCAL_CLUSTER_LOOPBACK)
            if kw["processes"]:
                kw.setdefault("host", "127.0.0.1")  # (in-process clusters use inproc://)
            cluster = LocalCluster(**kw)
            return cluster, Client(cluster)
        try:
            return None, Client(self.address, timeout=DASK_CONNECT_TIMEOUT)
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            first = (str(exc).splitlines() or [""])[0]
            raise LinvalError(
                f"cannot reach the Dask scheduler at {self.address!r} "
                f"({type(exc).__name__}: {first}); check the address "
                "(tcp://HOST:8786) or use --scheduler local"
            ) from None

    _conn: tuple[Any, Any] | None = None

    def open(self) -> None:
        """Connect now (to a remote scheduler: so that a bad address is refused before the
        results directory is touched); :meth:`run` uses this connection."""
        _need_dask()
        if self._conn is None:
            self._conn = self._connect()

    def close(self) -> None:
        """Close a connection :meth:`open` made and :meth:`run` did not use."""
        conn, self._conn = self._conn, None
        if conn is not None:
            with contextlib.suppress(Exception):
                conn[1].close(timeout=5)
            if conn[0] is not None:
                with contextlib.suppress(Exception):
                    conn[0].close(timeout=10)

    def run(self, tasks: Iterable[Task]) -> Iterator[dict[str, Any]]:
        _need_dask()
        import logging

        # distributed logs every lost connection and dead worker at ERROR level to stderr;
        # what matters reaches the user once, in linval's own words
        loggers = [
            logging.getLogger(n)
            for n in list(logging.root.manager.loggerDict)
            if n == "distributed" or n.startswith("distributed.")
        ]
        loggers.append(logging.getLogger("distributed"))
        levels = [lg.level for lg in loggers]
        for lg in loggers:  # each has its own level (distributed's logging config sets them)
            lg.setLevel(logging.CRITICAL)
        try:
            yield from self._run_quietly(tasks)
        finally:
            for lg, level in zip(loggers, levels, strict=True):
                lg.setLevel(level)

    def _run_quietly(self, tasks: Iterable[Task]) -> Iterator[dict[str, Any]]:
        conn, self._conn = self._conn, None
        cluster, client = conn if conn is not None else self._connect()
        try:
            yield from self._run(client, iter(tasks))
        finally:
            with contextlib.suppress(Exception):
                client.close(timeout=5)
            if cluster is not None:
                with contextlib.suppress(Exception):
                    cluster.close(timeout=10)

    def _nthreads(self, client) -> int | None:
        """Threads of the cluster's workers, or ``None`` when the scheduler does not answer."""
        try:
            return sum(client.sync(client.scheduler.ncores, callback_timeout=5).values())
        except Exception:  # lost connection, timeout
            return None

    @staticmethod
    def _executing(client) -> set[str]:
        """Keys the cluster's worker threads are executing now (empty if it cannot say)."""
        try:
            per_worker = client.run(_executing_keys, wait=True)
        except Exception:  # a worker gone mid-call, a lost connection
            return set()
        return {k for keys in per_worker.values() for k in keys}

    def _run(self, client, tasks: Iterator[Task]) -> Iterator[dict[str, Any]]:
        from distributed import wait as dask_wait
        from distributed.scheduler import KilledWorker

        nthreads = self._nthreads(client) or 1
        cap = 2 * nthreads
        flying: dict[Any, Task] = {}
        started: dict[Any, float] = {}  # when a future's clock started (for its timeout)
        suspects: list[Task] = []
        alone = False  # running the suspects one at a time
        serial = itertools.count()

        def submit(task: Task) -> None:
            fut = client.submit(
                execute_case,
                task[0],
                dict(task[1]),
                self.runner,
                None,
                key=f"linval-case-{task[0]}-{next(serial)}",
                pure=False,
            )
            flying[fut] = task

        def refill() -> None:
            limit = 1 if alone else cap
            while len(flying) < limit:
                nxt = next(tasks, None) if not alone else (suspects.pop(0) if suspects else None)
                if nxt is None:
                    return
                submit(nxt)

        refill()
        lost_since: float | None = None
        no_workers_since: float | None = None
        last_check = time.monotonic()
        last_exec = -math.inf
        while flying or suspects:
            if not flying:  # the rest of the campaign is done: now the suspects, alone
                alone = True
                refill()
                continue
            try:
                done, _ = dask_wait(
                    list(flying), timeout=DASK_POLL_S, return_when="FIRST_COMPLETED"
                )
            except TimeoutError:
                done = set()
            except Exception:  # the connection went while waiting
                done = set()
            now = time.monotonic()
            for fut in list(done):
                task = flying.pop(fut)
                started.pop(fut, None)
                rec = None
                if fut.status == "finished":
                    # a result held by a worker that dies before it is fetched is recomputed
                    # by the scheduler, and may then fail with KilledWorker: handled below
                    with contextlib.suppress(Exception):
                        rec = fut.result()
                if rec is None and fut.status == "cancelled" and client.status != "running":
                    lost_since = lost_since or now
                    rec = _dask_record(
                        task[0],
                        "interrupted",
                        "interrupted: its Dask task was cancelled (scheduler "
                        "connection lost); not a result: --resume runs it again",
                    )
                elif rec is None and not alone:
                    # a worker died under it (KilledWorker), or the task was lost with it:
                    # perhaps innocent, so it runs again alone once the rest is done
                    suspects.append(task)
                    fut.release()
                    continue
                elif rec is None:
                    exc = None if fut.status == "cancelled" else fut.exception()
                    if isinstance(exc, KilledWorker):
                        self.crashes += 1
                        rec = _dask_record(
                            task[0],
                            "failed",
                            "worker process crashed: run alone, it killed its "
                            f"Dask worker again (dask: KilledWorker: {exc})",
                        )
                    else:
                        what = "cancelled" if exc is None else f"{type(exc).__name__}: {exc}"
                        rec = _dask_record(
                            task[0],
                            "interrupted",
                            f"interrupted: dask: {what}; not a result: --resume runs it again",
                        )
                fut.release()
                yield rec
            # a case's clock starts when a worker thread starts executing it (not when it was
            # submitted: it may wait behind others, or behind a stuck case's thread)
            if self.timeout is not None and flying and now - last_exec >= DASK_POLL_S:
                last_exec = now  # one round trip to the workers a second, at most
                running = self._executing(client)
                for fut in flying:
                    if fut.key in running:
                        started.setdefault(fut, now)
            for fut, task in list(flying.items()):
                lim = None if self.timeout is None else self.timeout(task[1])
                t0 = started.get(fut)
                if lim is not None and t0 is not None and now - t0 >= lim:
                    flying.pop(fut)
                    started.pop(fut, None)
                    with contextlib.suppress(Exception):
                        client.cancel(fut, force=True)
                    yield _dask_record(
                        task[0],
                        "timeout",
                        f"timeout: still running after {now - t0:.0f} s (limit "
                        f"{lim:g} s, campaign.timeout_s or --case-timeout); "
                        "cancelled on Dask (the thread it ran on finishes it "
                        "in the background)",
                    )
            # health of the cluster
            connected = client.status == "running"
            lost_since = None if connected else (lost_since or now)
            if lost_since is not None and now - lost_since >= DASK_LOST_S:
                yield from self._give_up(
                    flying, f"the Dask scheduler was lost (no answer for {DASK_LOST_S:.0f} s)"
                )
                return
            if connected and now - last_check >= 5.0:
                last_check = now
                n = self._nthreads(client)
                if n is None:
                    lost_since = lost_since or now
                elif n == 0:
                    if no_workers_since is None:
                        no_workers_since = now
                        self.say(
                            "the Dask cluster has no workers; waiting up to "
                            f"{DASK_NO_WORKERS_S:.0f} s for one"
                        )
                    elif now - no_workers_since >= DASK_NO_WORKERS_S:
                        yield from self._give_up(
                            flying, f"the Dask cluster had no workers for {DASK_NO_WORKERS_S:.0f} s"
                        )
                        return
                else:
                    no_workers_since = None
            if not alone or not flying:
                refill()
        if lost_since is not None:
            yield from self._give_up({}, "the Dask scheduler was lost")

    def _give_up(self, flying: Mapping[Any, Task], why: str) -> Iterator[dict[str, Any]]:
        for task in flying.values():
            yield _dask_record(
                task[0], "interrupted", f"interrupted: {why}; not a result: --resume runs it again"
            )
        raise InfrastructureError(
            f"{why}: the run stopped; {len(flying)} case(s) in flight "
            "recorded as interrupted, finished cases kept; "
            "'linval run ... --resume' carries on"
        )


def _executing_keys(dask_worker) -> list[str]:
    """Run on each Dask worker: the keys of the tasks its threads are executing."""
    return [str(ts.key) for ts in dask_worker.state.executing if ts.state == "executing"]


def _dask_record(case_id: str, status: str, error: str) -> dict[str, Any]:
    return {
        "case_id": case_id,
        "status": status,
        "summary": {},
        "histories": None,
        "error": error,
        "elapsed_s": None,
        "worker": None,
    }


@dataclass(frozen=True)
class RunResult:
    """What one ``linval run`` did.

    Parameters
    ----------
    out_dir : Path
        The results directory.
    total : int
        Cases in the campaign.
    skipped : int
        Cases already recorded before this run.
    ran : int
        Cases run now.
    counts : mapping of str to int
        All cases of the campaign by status, after this run.
    summary_path : Path
        ``summary.parquet``.
    elapsed_s : float
        Wall-clock time of this run [s].
    crashes : int
        Times the local pool broke (a worker died) and was restarted.
    verdicts : mapping of str to int
        All cases by verdict: ``pass``, ``fail``, ``not judged``, ``not completed``
        (:func:`linval.campaign.verdict.case_verdict`).
    damaged : int
        Cases run again because their record or histories were damaged.
    notes : tuple of str
        Things said during the run (a stale lock taken over, ...).
    """

    out_dir: Path
    total: int
    skipped: int
    ran: int
    counts: Mapping[str, int] = field(default_factory=dict)
    summary_path: Path | None = None
    elapsed_s: float = 0.0
    crashes: int = 0
    verdicts: Mapping[str, int] = field(default_factory=dict)
    damaged: int = 0
    notes: tuple[str, ...] = ()


#: Campaigns larger than this are refused unless ``yes`` (``--yes``) is given.
MAX_CASES = 10_000
#: Least default time limit of a case [s].
MIN_TIMEOUT_S = 60.0
#: Default time limit per simulated second of flight [s/s]. A 20 s A4 or c172p case takes
#: 0.05-0.3 s here (10-20 s with its condition's first trim on a loaded machine): 20 s of wall
#: clock per simulated second is more than 60 times the slowest first case.
TIMEOUT_PER_FLIGHT_S = 20.0
#: Estimates for linval's own runner: preparing a condition (trim, linearise, engine fit) and
#: flying a 20 s case [s], measured on 2 shared cores (docs/campaigns.md).
PREPARE_S, CASE_S_PER_20S = 1.0, 0.3
#: Bytes of histories per stored time sample (21 float64 columns, LZ4 + byte-stream-split:
#: 243 KB for a 20 s A4 case at 120 Hz) and of a case record.
HISTORY_BYTES_PER_SAMPLE, RECORD_BYTES = 102.0, 3000.0
#: Integration step assumed where a campaign leaves it to the runner [s].
DEFAULT_DT = 1.0 / 120.0


def flights_of(case: Mapping[str, Any]) -> int:
    """Flights a case makes: 1, or every amplitude of a sweep (both signs when asked)."""
    sweep = case.get("sweep")
    if not sweep:
        return 1
    amps = sweep.get("amplitudes")
    n = int(amps.get("n", 1)) if isinstance(amps, Mapping) else len(amps or [1])
    return n * (2 if sweep.get("both_signs") else 1)


def default_timeout(case: Mapping[str, Any]) -> float:
    """The time limit of a case when none is given [s]: :data:`TIMEOUT_PER_FLIGHT_S` per
    simulated second of every flight it makes, at least :data:`MIN_TIMEOUT_S`."""
    flight = float(case.get("duration") or 20.0) * flights_of(case)
    return max(MIN_TIMEOUT_S, TIMEOUT_PER_FLIGHT_S * flight)


@dataclass(frozen=True)
class Estimate:
    """What a campaign will cost before it starts.

    Parameters
    ----------
    cases : int
        Cases to run now.
    seconds : float or None
        Estimated wall-clock time [s] (``None`` for a runner linval does not know).
    disk_bytes : float
        Estimated disk space of records and histories [bytes].
    free_bytes : float or None
        Free space where the results go [bytes].
    """

    cases: int
    seconds: float | None
    disk_bytes: float
    free_bytes: float | None

    def line(self) -> str:
        from linval.campaign.progress import _fmt_time

        t = (
            "unknown (custom runner)"
            if self.seconds is None
            else f"about {_fmt_time(self.seconds)}"
        )
        free = "" if self.free_bytes is None else f" of {_fmt_bytes(self.free_bytes)} free"
        return (
            f"{self.cases} cases to run, estimated time {t}, disk about "
            f"{_fmt_bytes(self.disk_bytes)}{free}"
        )


def _fmt_bytes(n: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if abs(n) < 1000 or unit == "TB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} TB"  # pragma: no cover


def estimate(
    campaign: Campaign, todo: Iterable[Mapping[str, Any]], out_dir: Path, workers: int
) -> Estimate:
    """Time and disk a campaign's remaining cases will take (see the constants above)."""
    from linval.campaign.spec import DEFAULT_RUNNER

    n, flight_s, samples, conditions = 0, 0.0, 0.0, set()
    for case in todo:
        n += 1
        dur = float(case.get("duration") or 20.0)
        flight_s += dur * flights_of(case)
        samples += dur / float(case.get("dt") or DEFAULT_DT) + 1
        conditions.add(affinity_key(case))
    seconds = None
    if campaign.runner == DEFAULT_RUNNER:
        seconds = (PREPARE_S * len(conditions) + CASE_S_PER_20S * flight_s / 20.0) / max(
            1, min(workers, n or 1)
        )
    where = Path(out_dir).resolve()
    while not where.exists() and where != where.parent:
        where = where.parent
    try:
        free = float(shutil.disk_usage(where).free)
    except OSError:
        free = None
    return Estimate(n, seconds, samples * HISTORY_BYTES_PER_SAMPLE + n * RECORD_BYTES, free)


def run_campaign(
    campaign: Campaign,
    out_dir: str | Path,
    *,
    workers: int | None = None,
    scheduler: str | None = None,
    resume: bool = False,
    force: bool = False,
    retry_failed: bool = False,
    progress: bool | Progress = True,
    dask_kwargs: Mapping[str, Any] | None = None,
    allow_runner: bool = False,
    case_timeout: float | None = None,
    yes: bool = False,
) -> RunResult:
    """Run every case of ``campaign`` not yet recorded in ``out_dir``.

    Parameters
    ----------
    campaign : Campaign
        From :func:`linval.campaign.load_campaign`.
    out_dir : str or Path
        Results directory (created).
    workers : int, optional
        Local worker processes, or LocalCluster workers with ``scheduler="local"``.
    scheduler : str, optional
        Dask scheduler address or ``"local"``; ``None`` uses the local process pool.
    resume : bool
        Keep the results already in ``out_dir`` and run only the missing cases (and those
        ``interrupted`` or damaged).
    force : bool
        Delete the results already in ``out_dir`` and start over.
    retry_failed : bool
        With ``resume``: run the cases recorded as ``failed`` or ``timeout`` again too.
    progress : bool or Progress
        Show progress on stderr (a bar on a terminal, lines otherwise).
    dask_kwargs : mapping, optional
        Extra LocalCluster arguments (tests use ``processes=False``).
    allow_runner : bool
        Accept a ``campaign.runner`` that no installed distribution declares as an entry point
        of ``linval.runners`` (it is imported and run).
    case_timeout : float, optional
        Time limit of every case [s]; default ``campaign.timeout_s``, else
        :func:`default_timeout`.
    yes : bool
        Run even a campaign of more than :data:`MAX_CASES` cases, or one whose estimated
        disk space is more than is free.

    Raises
    ------
    LinvalError
        ``out_dir`` holds results and neither ``resume`` nor ``force`` was given; or they were
        produced with other versions or aircraft files (resume would mix them); the runner
        is not allowed; the campaign is too large without ``yes``.
    InfrastructureError
        The Dask scheduler or every worker was lost (cases in flight are ``interrupted``).
    """
    from linval.campaign.worker import check_runner

    t0 = time.monotonic()
    store = ResultStore(out_dir)
    if resume and force:
        raise LinvalError(
            "--resume keeps the results in the directory and --force deletes them: choose one"
        )
    if case_timeout is not None and not (case_timeout > 0 and math.isfinite(case_timeout)):
        raise LinvalError(
            f"--case-timeout must be a positive number of seconds, got {case_timeout!r}"
        )
    if workers is not None and int(workers) < 1:
        raise LinvalError(f"--workers must be at least 1, got {workers}")
    if scheduler is not None:
        check_scheduler_address(scheduler)
        _need_dask()
    if store.root.exists() and not store.root.is_dir():
        raise LinvalError(f"--out {store.root} is a file, not a directory: choose a directory")
    try:  # a runner that cannot be imported would fail every case: say so once, up front
        check_runner(campaign.runner, allow_runner)
        resolve_runner(campaign.runner)
    except ConfigError as exc:
        raise ConfigError(campaign.source, "campaign.runner", exc.reason) from None
    notes: list[str] = []
    quiet = progress is False

    def say(text: str) -> None:
        notes.append(text)
        if not quiet:
            print(f"linval run: {text}", file=sys.stderr, flush=True)

    limit = campaign_timeout(campaign, case_timeout)
    if scheduler is None:
        executor: LocalExecutor | DaskExecutor = LocalExecutor(
            campaign.runner, workers, store.histories_dir, timeout=limit
        )
    else:
        executor = DaskExecutor(
            campaign.runner, scheduler, workers, dask_kwargs, timeout=limit, say=say
        )
        if scheduler != "local":
            executor.open()  # an unreachable scheduler is refused before DIR is touched
    try:
        base_dir = Path(campaign.source).parent if campaign.source else None
        manifest = build_manifest(campaign, base_dir)
        if not force and store.root.is_dir() and store.has_results():
            _refuse_to_mix(store, manifest, resume)  # before the lock file: nothing written
        with store.lock(note=say):
            return _run_locked(
                campaign,
                store,
                t0,
                executor,
                resume=resume,
                force=force,
                retry_failed=retry_failed,
                progress=progress,
                workers=workers,
                yes=yes,
                say=say,
                notes=notes,
                manifest=manifest,
            )
    except PermissionError as exc:
        raise LinvalError(
            f"cannot write in {store.root}: {exc.strerror or exc} "
            f"({exc.filename or store.root}); choose another --out"
        ) from None
    except (NotADirectoryError, FileExistsError, IsADirectoryError) as exc:
        raise LinvalError(
            f"cannot use {store.root} as the results directory: "
            f"{exc.strerror or exc} ({exc.filename}); choose another --out"
        ) from None
    except OSError as exc:
        if exc.errno in (errno.EROFS, errno.ENOSPC, errno.EDQUOT):
            raise LinvalError(
                f"cannot write in {store.root}: {exc.strerror} ({exc.filename or store.root})"
            ) from None
        raise
    finally:
        if isinstance(executor, DaskExecutor):
            executor.close()


def _refuse_to_mix(store: ResultStore, manifest: Mapping[str, Any], resume: bool) -> None:
    """Refuse a run into a directory holding results, unless resuming the same models."""
    from linval.campaign.store import DamagedStoreError

    try:
        old = store.read_manifest() or {}
    except DamagedStoreError as exc:
        raise LinvalError(
            f"{exc}: cannot tell which linval, JSBSim and aircraft files the results "
            f"in {store.root} were produced with; use --force to start over, or "
            "another --out"
        ) from None
    if not resume:
        raise LinvalError(
            f"{store.root} already holds results ({len(store.done_ids())} cases, "
            f"campaign {old.get('campaign', {}).get('name', '?')!r}); pass --resume "
            "to run only the missing cases, --force to delete them and start over, "
            "or choose another --out"
        )
    conflicts = manifest_conflicts(old, manifest)
    if conflicts:
        raise LinvalError(
            f"cannot resume in {store.root}: its results were produced with "
            + "; ".join(conflicts)
            + ". Mixing them would give an inconsistent summary: use --force to start "
            "over, or another --out"
        )


def _run_locked(
    campaign: Campaign,
    store: ResultStore,
    t0: float,
    executor,
    *,
    workers,
    resume,
    force,
    retry_failed,
    progress,
    yes,
    say,
    notes,
    manifest,
) -> RunResult:
    from linval.campaign.store import RETRY_STATUSES, DamagedStoreError
    from linval.campaign.verdict import count_verdicts

    if store.has_results():
        if force:
            store.clear()
        else:
            _refuse_to_mix(store, manifest, resume)

    wanted = set(campaign.ids)
    done: set[str] = set()
    # up to ROWS_PER_GROUP cases the compaction takes the records from memory, instead of
    # reading them back: those checked here (old) and those the committer stores
    keep = len(campaign) <= ROWS_PER_GROUP
    old: dict[str, dict[str, Any]] = {}
    damaged = []
    for rec in store.iter_records(wanted, damaged):
        why = store.check_histories(rec)
        if why:
            damaged.append(DamagedStoreError(store.root / str(rec["histories"]), why).damage)
        elif rec["status"] in RETRY_STATUSES:
            continue
        elif retry_failed and rec["status"] in ("failed", "timeout"):
            continue
        else:
            done.add(rec["case_id"])
            if keep:
                old[rec["case_id"]] = rec
    todo = [(c.case_id, c.content) for c in campaign.cases if c.case_id not in done]
    nworkers = int(workers or default_workers())
    est = estimate(campaign, (c for _, c in todo), store.root, nworkers)
    if not yes:
        if len(campaign) > MAX_CASES:
            raise LinvalError(
                f"{campaign.source or campaign.name}: {len(campaign)} cases is "
                f"more than {MAX_CASES} ({est.line()}); pass --yes to run it "
                "anyway, or split the campaign"
            )
        if est.free_bytes is not None and est.disk_bytes > est.free_bytes:
            raise LinvalError(
                f"{est.line()}: not enough free disk in {store.root}; free some "
                "space, choose another --out, or pass --yes to try anyway"
            )
    store.prepare()
    if damaged:
        ids = sorted({d.case_id for d in damaged if d.case_id})
        say(
            f"{len(ids)} damaged case(s) will run again: "
            + "; ".join(str(d) for d in damaged[:5])
            + (" ..." if len(damaged) > 5 else "")
        )
        for cid in ids:  # their damaged files would otherwise stay beside the new ones
            store.record_path(cid).unlink(missing_ok=True)
    store.write_text("campaign.toml", campaign.text)
    store.write_manifest(manifest)
    if todo:  # a summary of the old state must not outlive a run killed part-way
        store.summary_path.unlink(missing_ok=True)
        (store.root / "timing.parquet").unlink(missing_ok=True)
    if progress is not False and todo:
        say(est.line())

    by_id = {c.case_id: c for c in campaign.cases}
    bar = (
        progress
        if isinstance(progress, Progress)
        else Progress(len(campaign), len(done), enabled=bool(progress))
    )
    try:
        # finished cases are committed (fsynced, renamed) by the committer's thread: the
        # loop hands the workers their next cases without waiting for the disk
        with store.committer(keep) as committer, contextlib.closing(executor.run(todo)) as records:
            for rec in records:
                case = by_id[rec["case_id"]]
                rec["case"] = dict(case.content)
                rec["labels"] = dict(case.labels)
                committer.put(rec)
                bar.update(rec["case_id"], rec["status"], rec.get("error"))
    finally:
        bar.close()
    recs: list[dict[str, Any]] = []
    # the old records were checked when the run started and the new ones are its own
    known = {**old, **committer.stored} if keep else None
    store.compact(campaign.ids, records=recs, verify=False, known=known)
    counts: dict[str, int] = {}
    for rec in recs:
        counts[rec["status"]] = counts.get(rec["status"], 0) + 1
    verdicts = count_verdicts(recs, total=len(campaign))
    return RunResult(
        out_dir=store.root,
        total=len(campaign),
        skipped=len(done),
        ran=len(todo),
        counts=counts,
        summary_path=store.summary_path,
        elapsed_s=time.monotonic() - t0,
        crashes=getattr(executor, "crashes", 0),
        verdicts=verdicts,
        damaged=len({d.case_id for d in damaged if d.case_id}),
        notes=tuple(notes),
    )


def campaign_timeout(
    campaign: Campaign, case_timeout: float | None = None
) -> Callable[[Mapping[str, Any]], float]:
    """The time limit of each case [s]: ``case_timeout``, else the campaign's ``timeout_s``,
    else :func:`default_timeout`."""
    fixed = case_timeout if case_timeout is not None else getattr(campaign, "timeout_s", None)
    if fixed is not None:
        return lambda case: float(fixed)
    return default_timeout
