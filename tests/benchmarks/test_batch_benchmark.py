"""``benchmarks/run.py batch`` runs its variants through deployer.batch and keeps its
figures and report. Not timed: two very short variants, checked for the output only."""
import json

import run


def test_run_py_batch_reports_the_pool_against_the_sequential_runs(tmp_path, capsys):
    out = tmp_path / "batch.json"
    assert run.main(["batch", "--batch-n", "2", "--batch-seconds", "0.05", "--workers", "2",
                     "--json", str(out)]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0] == "batch (2 variants x 0.05 s, 2 worker processes):"
    assert text[1].lstrip().startswith("sequential") and text[2].lstrip().startswith("parallel")
    assert text[3].endswith("results identical to the sequential runs: True")
    f = json.loads(out.read_text())["batch"]
    assert (f["n"], f["workers"], f["scheduler"], f["results_identical"]) == (2, 2, None, True)
    assert f["parallel_wall"] > 0 and f["speedup"] == f["sequential_wall"] / f["parallel_wall"]
