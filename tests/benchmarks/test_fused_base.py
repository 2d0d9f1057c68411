"""On SERGIO's base graph the fused schedule records exactly what the plain loop does.

Not timed: a short run of each, every output port recorded every tick, compared as text.
"""
import base_run


def _record(tmp_path, fused):
    path = tmp_path / f"{'fused' if fused else 'plain'}.csv"

    def setup(session):
        session.engine.fused = fused

    figures = base_run.run_base(0.3, seed=1, record=str(path), setup=setup, workdir=str(tmp_path))
    return path.read_text(), figures


def test_fused_and_plain_schedules_record_the_same_base_run(tmp_path):
    fused, f1 = _record(tmp_path, True)
    plain, f2 = _record(tmp_path, False)
    assert fused.count("\n") == 301  # header and one row per tick
    assert fused == plain
    assert f1["norm2"] == f2["norm2"] and f1["sim_seconds"] == f2["sim_seconds"]
