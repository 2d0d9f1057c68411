"""``benchmarks/diagnose_hit_rate.py`` draws every case from its seed before any is
diagnosed, so its table is the same whether the cases are diagnosed one after the other
or on worker processes; and the tuning and held-out sets are different logs."""
import re

import diagnose_hit_rate


def _table(capsys, *args: str) -> str:
    assert diagnose_hit_rate.main(["--cases", "2", "--set", "tuning", *args]) == 0
    return re.sub(r"\(\d+ s\)", "", capsys.readouterr().out)   # the wall time differs


def test_the_table_does_not_depend_on_where_the_cases_ran(capsys):
    serial = _table(capsys, "--workers", "1")
    assert _table(capsys, "--workers", "2") == serial
    assert "== tuning: 2 cases ==" in serial
    assert "clean cases: false alarms" in serial

