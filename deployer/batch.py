"""Run one function over many items: serially, on a local process pool, or on Dask.

Sweeps, FRF campaigns, fault campaigns and diagnosis batches are many independent runs
of one function. ``run_batch(fn, items)`` returns ``[fn(x) for x in items]`` in input
order, computed

- with ``workers=1``: in this process, one after the other (breakpoints and tracebacks
  work: for debugging);
- by default: on a local process pool (``workers`` processes, default one per core);
- with ``scheduler="tcp://HOST:8786"``: on the running Dask cluster of that scheduler;
  with ``scheduler="local"``: on a Dask ``LocalCluster`` of ``workers`` processes
  started for the call (needs ``pip install '.[dask]'``; docs/batch.md).

``fn`` and the items go to the workers by pickle: ``fn`` must be a module-level function
(or a ``functools.partial`` of one) of a module the workers can import. Dask sends the
functions of the script being run (``__main__``) by value, so a script's own functions
work on a cluster whose workers have the project installed; lambdas and nested
functions work only with ``workers=1``. Tasks may run at the same time in separate
processes: a task must not share files with another (give each its own temporary
directory) and should return data rather than write it, since a cluster worker's disk
is not the caller's.
"""
from __future__ import annotations

import argparse
import contextlib
import gc
import logging
import os
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from typing import Any, TypeVar

from .core.errors import DeployerError

T = TypeVar("T")
R = TypeVar("R")

INSTALL_DASK = "pip install '.[dask]'"
#: [s] a batch is quiet this long; after it, progress lines at most once a second
QUIET_FOR = 2.0


class BatchError(DeployerError):
    """The batch could not run (no Dask, no scheduler at the address, bad options) or a
    task failed (``TaskError``)."""


@dataclass(frozen=True)
class Failure:
    """An item whose task raised, or whose worker died."""
    index: int          # position in ``items``
    item: str           # ``str(item)``, shortened
    error: str          # "TypeName: message"
    traceback: str = ""  # the worker's traceback, when there is one


class TaskError(BatchError):
    """Tasks failed. ``failures`` names them; ``results`` has every result computed, in
    input order, ``None`` where there is none (failed, or not run after a failure)."""

    def __init__(self, failures: list[Failure], results: list[Any]) -> None:
        self.failures = failures
        self.results = results
        first = failures[0]
        more = f" ({len(failures) - 1} more failed)" if len(failures) > 1 else ""
        super().__init__(f"items[{first.index}] ({first.item}) failed: {first.error}{more}")


@dataclass(frozen=True)
class _Raised:
    """What a task returns instead of raising: every backend then reports a failure the
    same way, and an exception that does not pickle still reaches the caller."""
    error: str
    traceback: str


def _error_text(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def _lost(exc: BaseException) -> _Raised:
    """A task that never ran or whose result never came back: say why, with the usual
    cause of a pickling failure."""
    text = _error_text(exc)
    if "pickle" in text.lower() or "serializ" in text.lower():
        text += " (fn, the items and the results must pickle: a module-level function, docs/batch.md)"
    return _Raised(text, "")


def _label(item: Any, width: int = 100) -> str:
    text = str(item)
    return text if len(text) <= width else text[:width - 3] + "..."


def _call(fn: Callable[[T], R], item: T) -> R | _Raised:
    """One task, on a worker."""
    try:
        return fn(item)
    except Exception as exc:
        return _Raised(_error_text(exc), traceback.format_exc())


def run_batch(fn: Callable[[T], R], items: Iterable[T], *, scheduler: str | None = None,
              workers: int | None = None, progress: bool | Callable[[int, int], None] = True,
              keep_going: bool = False, connect_timeout: float = 10.0) -> list[R]:
    """``[fn(item) for item in items]``, on the backend chosen (module docstring).

    A task that raises stops the batch (tasks not started are cancelled) with a
    ``TaskError`` naming the item; with ``keep_going`` every task runs and the
    ``TaskError`` carries all failures and the other results. ``progress``: True prints
    "batch: done/total" on stderr once the batch has run for a few seconds, a callable is
    called with (done, total) after every task, False is silent. ``connect_timeout`` [s]:
    how long to try to reach a scheduler. Raises ``BatchError`` when the backend cannot
    start (with the reason and what to do).
    """
    items = list(items)
    if workers is not None and workers < 1:
        raise BatchError(f"workers must be at least 1, got {workers}")
    if scheduler not in (None, "local") and workers is not None:
        raise BatchError(f"workers={workers} applies to this machine; the cluster at {scheduler} runs the "
                         f"workers started for it (dask worker {scheduler} --nworkers N)")
    if not items:
        return []
    if scheduler is not None:
        outcomes = _dask(fn, items, scheduler, workers, connect_timeout)
    elif workers == 1:
        outcomes = _serial(fn, items)
    else:
        outcomes = _pool(fn, items, workers or os.cpu_count() or 1)
    results: list[Any] = [None] * len(items)
    failures: list[Failure] = []
    cause: BaseException | None = None
    report = _Progress(len(items), progress)
    with contextlib.closing(outcomes):    # closing cancels what has not run yet
        for done, (i, out) in enumerate(outcomes, 1):
            if isinstance(out, _Raised):
                failures.append(Failure(i, _label(items[i]), out.error, out.traceback))
                cause = cause or getattr(out, "exc", None)
                if not keep_going:
                    break
            else:
                results[i] = out
            report(done)
    if failures:
        raise TaskError(failures, results) from cause
    return results


# -- backends: each yields (index, result or _Raised) as tasks finish ---------------------------
@dataclass(frozen=True)
class _RaisedHere(_Raised):
    exc: BaseException     # serial runs keep the exception: TaskError chains it


def _serial(fn: Callable[[T], R], items: list[T]) -> Iterator[tuple[int, Any]]:
    for i, item in enumerate(items):
        try:
            out: Any = fn(item)
        except Exception as exc:
            out = _RaisedHere(_error_text(exc), traceback.format_exc(), exc)
        yield i, out


def _pool(fn: Callable[[T], R], items: list[T], workers: int) -> Iterator[tuple[int, Any]]:
    from concurrent.futures import ProcessPoolExecutor, as_completed

    pool = ProcessPoolExecutor(max_workers=min(workers, len(items)))
    try:
        index = {pool.submit(_call, fn, item): i for i, item in enumerate(items)}
        for fut in as_completed(index):
            try:
                out = fut.result()
            except Exception as exc:  # the worker died, or fn, the item or the result do not pickle
                out = _lost(exc)
            yield index[fut], out
    finally:
        # on a failure (or Ctrl-C) drop the queued tasks; the running ones finish
        pool.shutdown(wait=True, cancel_futures=True)


def _dask(fn: Callable[[T], R], items: list[T], scheduler: str, workers: int | None,
          timeout: float) -> Iterator[tuple[int, Any]]:
    try:
        import distributed
    except ImportError:
        raise BatchError(f"--scheduler {scheduler} needs Dask (dask.distributed), which is not installed: "
                         f"{INSTALL_DASK}") from None
    # a LocalCluster's scheduler runs in this process: its INFO lines (and the tracebacks
    # of connections closed on the way out) would reach the script's own log handlers;
    # warnings still do
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(max(level, logging.WARNING))
    try:
        cluster, client = _connect(distributed, scheduler, workers, timeout)
        try:
            yield from _dask_tasks(distributed, client, fn, items)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    finally:
        logger.setLevel(level)


def _connect(distributed: Any, scheduler: str, workers: int | None, timeout: float) -> tuple[Any, Any]:
    if scheduler == "local":
        # one thread per worker: the simulation holds the GIL, and tasks may change the
        # working directory, which threads of one process share; any free port for the
        # dashboard (8787 may be taken)
        n = workers or os.cpu_count() or 1
        # a Client whose connection failed earlier in this process may still await
        # collection: its __del__ closes its event loop, and run inside LocalCluster's
        # own loop start it deadlocks distributed (seen: a test run hung there)
        gc.collect()
        for attempt in (1, 2):
            try:
                cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                                   dashboard_address=":0")
                break
            except (AssertionError, OSError, TimeoutError) as exc:
                # distributed gives its IO-loop thread 10 s to start (an AssertionError
                # after that): on a saturated machine that can pass, so once more
                if attempt == 2:
                    raise BatchError(f"cannot start a local Dask cluster of {n} workers: "
                                     f"{_error_text(exc) or 'its event loop did not start'}") from None
        return cluster, distributed.Client(cluster)
    try:
        return None, distributed.Client(scheduler, timeout=timeout)
    except (OSError, ValueError) as exc:
        problem = str(exc)
    # raised outside the except clause: the failed Client's frames stay out of the
    # error's context, so the half-made Client is collected now, not at a random later time
    gc.collect()
    raise BatchError(f"cannot reach a Dask scheduler at {scheduler}: {problem}. Start one with 'dask scheduler' "
                     f"and workers with 'dask worker {scheduler}', or use --scheduler local "
                     f"(docs/batch.md)")


def _dask_tasks(distributed: Any, client: Any, fn: Callable[[T], R], items: list[T]
                ) -> Iterator[tuple[int, Any]]:
    index: dict[str, int] = {}
    futures: list[Any] = []
    try:
        for i, item in enumerate(items):
            try:
                fut = client.submit(_call, fn, item, pure=False)
            except Exception as exc:  # fn or the item does not serialise
                yield i, _lost(exc)
                continue
            index[fut.key] = i
            futures.append(fut)
        for fut in distributed.as_completed(futures):
            try:
                out = fut.result()
            except Exception as exc:  # the worker died (KilledWorker), or something did not pickle
                out = _lost(exc)
            yield index[fut.key], out
    finally:
        client.cancel([f for f in futures if not f.done()])


class _Progress:
    """done/total on stderr: quiet for short batches, at most a line a second."""

    def __init__(self, total: int, progress: bool | Callable[[int, int], None]) -> None:
        self.total, self.progress = total, progress
        self.start = self.last = time.monotonic()

    def __call__(self, done: int) -> None:
        if callable(self.progress):
            self.progress(done, self.total)
            return
        now = time.monotonic()
        if self.progress and now - self.start >= QUIET_FOR and (now - self.last >= 1.0 or done == self.total):
            self.last = now
            print(f"batch: {done}/{self.total} done ({now - self.start:.0f} s)", file=sys.stderr, flush=True)


# -- the command-line flags every batch script shares -----------------------------------------
def _workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: at least 1")
    return n


@dataclass(frozen=True)
class BatchOptions:
    """``--scheduler`` and ``--workers`` of a command line, the same in every script."""
    scheduler: str | None = None
    workers: int | None = None

    @staticmethod
    def add_arguments(parser: argparse.ArgumentParser) -> None:
        """Add ``--scheduler ADDRESS|local`` and ``--workers N`` to ``parser``."""
        g = parser.add_argument_group("where the runs go (docs/batch.md)")
        g.add_argument("--scheduler", metavar="ADDRESS|local",
                       help="run on a Dask cluster: its scheduler's address (tcp://HOST:8786), or 'local' "
                       f"to start one on this machine for the run ({INSTALL_DASK})")
        g.add_argument("--workers", type=_workers, metavar="N",
                       help="worker processes on this machine (default: one per core; 1: one run after "
                       "the other in this process)")

    @classmethod
    def from_args(cls, args: argparse.Namespace) -> "BatchOptions":
        """The options parsed by a parser given ``add_arguments``."""
        return cls(args.scheduler, args.workers)

    def run(self, fn: Callable[[T], R], items: Iterable[T], **kwargs: Any) -> list[R]:
        """``run_batch`` with these options."""
        return run_batch(fn, items, scheduler=self.scheduler, workers=self.workers, **kwargs)


__all__ = ["BatchError", "BatchOptions", "Failure", "TaskError", "run_batch"]
