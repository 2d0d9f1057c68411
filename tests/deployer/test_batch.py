"""deployer.batch: one API over a serial loop, a local process pool and Dask; results in
input order, failures naming their item, clear errors when the backend cannot start."""
from __future__ import annotations

import argparse
import os
import sys

import pytest

from batch_tasks import die, later_first, work
from deployer import batch
from deployer.batch import BatchError, BatchOptions, TaskError, run_batch

ITEMS = [3, 0, 7, 1, 5]


def test_results_come_in_input_order_although_tasks_finish_in_another():
    done: list[tuple[int, int]] = []
    assert run_batch(later_first, range(5), workers=2, progress=lambda d, n: done.append((d, n))) == \
        [0, 1, 4, 9, 16]
    assert done == [(1, 5), (2, 5), (3, 5), (4, 5), (5, 5)]


def test_serial_runs_in_this_process_the_pool_in_others_with_the_same_results():
    serial = run_batch(work, ITEMS, workers=1)
    pool = run_batch(work, ITEMS, workers=2)
    assert [v for v, _ in serial] == [v for v, _ in pool]
    assert {pid for _, pid in serial} == {os.getpid()}
    assert os.getpid() not in {pid for _, pid in pool}


def test_an_empty_batch_starts_nothing():
    assert run_batch(work, [], scheduler="tcp://127.0.0.1:1") == []


@pytest.mark.parametrize("workers", [1, 2])
def test_a_failing_task_names_its_item_and_stops_the_batch(workers):
    with pytest.raises(TaskError) as info:
        run_batch(work, [1, -4, 2], workers=workers)
    assert str(info.value).startswith("items[1] (-4) failed: ValueError: negative item -4")
    (failure,) = info.value.failures
    assert failure.index == 1 and "in work" in failure.traceback


def test_keep_going_runs_every_task_and_keeps_the_other_results():
    with pytest.raises(TaskError) as info:
        run_batch(work, [1, -4, 2, -5], workers=2, keep_going=True)
    err = info.value
    assert [f.index for f in sorted(err.failures, key=lambda f: f.index)] == [1, 3]
    assert "(1 more failed)" in str(err)
    assert err.results[1] is None and err.results[3] is None
    assert err.results[0][0] == work(1)[0] and err.results[2][0] == work(2)[0]


def test_serial_failure_chains_the_original_exception_for_debugging():
    with pytest.raises(TaskError) as info:
        run_batch(work, [-1], workers=1)
    assert isinstance(info.value.__cause__, ValueError)


def test_a_function_that_does_not_pickle_says_so():
    with pytest.raises(TaskError, match="must pickle: a module-level function"):
        run_batch(lambda x: x, [1], workers=2)


def test_a_dead_worker_fails_the_batch_instead_of_hanging():
    with pytest.raises(TaskError, match="BrokenProcessPool"):
        run_batch(die, range(4), workers=2)


def test_progress_on_stderr_only_once_a_batch_takes_a_while(capsys, monkeypatch):
    run_batch(work, ITEMS, workers=1)
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(batch, "QUIET_FOR", 0.0)
    run_batch(work, ITEMS, workers=1)
    assert capsys.readouterr().err.splitlines()[-1].startswith("batch: 5/5 done (")


def test_bad_worker_counts_are_refused():
    with pytest.raises(BatchError, match="at least 1"):
        run_batch(work, ITEMS, workers=0)
    with pytest.raises(BatchError, match="dask worker tcp://10.0.0.1:8786 --nworkers N"):
        run_batch(work, ITEMS, scheduler="tcp://10.0.0.1:8786", workers=4)


def test_without_dask_the_error_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)    # import distributed -> ImportError
    with pytest.raises(BatchError, match=r"not installed: pip install '\.\[dask\]'"):
        run_batch(work, ITEMS, scheduler="local")


@pytest.mark.parametrize("address, reason", [
    ("tcp://127.0.0.1:1", "Timed out trying to connect"),    # nothing listens on port 1
    ("nohost", "missing port number"),
])
def test_an_unreachable_scheduler_is_a_clear_error(address, reason):
    pytest.importorskip("distributed")
    with pytest.raises(BatchError) as info:
        run_batch(work, ITEMS, scheduler=address, connect_timeout=0.5)
    text = str(info.value)
    assert text.startswith(f"cannot reach a Dask scheduler at {address}: ")
    assert reason in text and "'dask scheduler'" in text and "docs/batch.md" in text


def test_a_local_dask_cluster_gives_the_serial_results_and_names_failures():
    """A real LocalCluster of two worker processes (a few seconds)."""
    pytest.importorskip("distributed")
    with pytest.raises(TaskError) as info:
        run_batch(work, [*ITEMS, -2], scheduler="local", workers=2, keep_going=True)
    err = info.value
    assert [(f.index, f.error) for f in err.failures] == [(5, "ValueError: negative item -2")]
    assert [v for v, _ in err.results[:5]] == [v for v, _ in run_batch(work, ITEMS, workers=1)]
    pids = {pid for _, pid in err.results[:5]}
    assert os.getpid() not in pids and 1 <= len(pids) <= 2


def test_batch_options_give_every_script_the_same_flags():
    p = argparse.ArgumentParser()
    BatchOptions.add_arguments(p)
    assert BatchOptions.from_args(p.parse_args([])) == BatchOptions(None, None)
    opts = BatchOptions.from_args(p.parse_args(["--scheduler", "local", "--workers", "3"]))
    assert opts == BatchOptions("local", 3)
    assert BatchOptions(workers=1).run(work, [2])[0][1] == os.getpid()
    for bad in ("0", "two"):
        with pytest.raises(SystemExit):
            p.parse_args(["--workers", bad])


def test_a_local_cluster_that_cannot_start_is_tried_twice_then_named(monkeypatch):
    distributed = pytest.importorskip("distributed")
    tries = []

    def stalled(**kwargs):
        tries.append(kwargs["n_workers"])
        raise AssertionError  # what distributed raises when its IO loop does not start in 10 s
    monkeypatch.setattr(distributed, "LocalCluster", stalled)
    with pytest.raises(BatchError, match="cannot start a local Dask cluster of 2 workers"):
        run_batch(work, ITEMS, scheduler="local", workers=2)
    assert tries == [2, 2]
