"""``benchmarks/diagnose_hit_rate.py`` draws every case first, so its table is the same
whether the cases are diagnosed one after the other or on worker processes, and the
same as before the cases went to a batch (seed 5, noise x30: a table with misses)."""
import re

import diagnose_hit_rate


def _table(capsys, *args: str) -> str:
    assert diagnose_hit_rate.main(["--cases", "1", "--seed", "5", "--noise-factor", "30", *args]) == 0
    return re.sub(r"cases, \d+ s\)", "cases)", capsys.readouterr().out)   # the wall time differs


def test_the_table_does_not_depend_on_where_the_cases_ran(capsys):
    serial = _table(capsys, "--workers", "1")
    assert _table(capsys, "--workers", "2") == serial
    rows = {line[:30].strip(): line[30:].split() for line in serial.splitlines()[2:-1]}
    assert rows["offset"][0] == rows["time_delay"][0] == rows["asymmetric_friction"][0] == "0/1"
    assert rows["asymmetric_friction"][2] == "1/1"                # an extra finding
    assert serial.splitlines()[-1] == "overall hit rate                 70.0 %   (10 cases)"
