"""The independent `diagnose axis` check (benchmarks/diagnose_external.py), end to end on two
small cases: a clean rig gives no finding that explains 15 % or more, and a strong hidden
Coulomb friction is named and sized. Seed 7: both at 500 Hz, the clean rig with a known
2-sample actuator delay in its nominal model."""
import json

import diagnose_external as de

SEED = 7


def test_clean_and_coulomb_end_to_end(tmp_path):
    out = tmp_path / "external.json"
    assert de.main(["--kinds", "coulomb_friction,clean", "--cases", "1", "--clean", "1",
                    "--seed", str(SEED), "--json", str(out)]) == 0
    rows = {r["kind"]: r for r in json.loads(out.read_text())["cases"]}

    clean = rows["clean"]
    assert clean["rc"] == 0, clean.get("stderr")
    assert clean["outcome"] == "ok"
    for f in clean["findings"]:
        assert f["gain"] < de.FALSE_ALARM_GAIN and (f["holdout_gain"] or 0.0) < de.FALSE_ALARM_GAIN

    coulomb = rows["coulomb_friction"]
    assert coulomb["rc"] == 0, coulomb.get("stderr")
    assert coulomb["fraction"] >= 0.25          # a strong effect: the case is what it says
    assert coulomb["outcome"] == "hit" and coulomb["top"]
    assert coulomb["error"] < 0.05               # the Coulomb change within 5 %
    assert not coulomb["extra"]


def test_a_held_command_s_half_sample_is_the_tool_s_to_know_not_a_finding(tmp_path):
    # clean-10001 (1000 Hz): the logged command acts half a sample after it is logged. Told
    # so (the command line's default --effort command), the tool finds nothing; told the
    # effort is a sampled measurement with a model of no delay, it finds that half sample
    rows = {}
    for hold in ("tool", "none"):
        out = tmp_path / f"{hold}.json"
        assert de.main(["--kinds", "clean", "--clean", "1", "--seed", "1", "--hold", hold,
                        "--json", str(out)]) == 0
        rows[hold] = json.loads(out.read_text())["cases"][0]
    assert rows["tool"]["rc"] == 0 and rows["tool"]["findings"] == []
    found = rows["none"]["findings"]
    assert [f["cause"] for f in found] == ["time_delay"]
    fs = rows["none"]["rate_hz"]
    assert abs(found[0]["parameters"]["delay"] * fs - 0.5) < 0.1


def test_a_part_that_stood_in_for_a_richer_finding_must_pass_on_its_own(tmp_path):
    # offset-100 (2000 Hz) with the half sample left to find: the backward pass replaced
    # a richer finding by its parts and kept one (viscous friction) whose own gain was
    # 0.7 % and held-out gain -4.6 %; every part must pass the forward test in its place
    out = tmp_path / "offset.json"
    assert de.main(["--kinds", "offset", "--cases", "1", "--clean", "0", "--seed", "100",
                    "--hold", "none", "--json", str(out)]) == 0
    row = json.loads(out.read_text())["cases"][0]
    assert row["rc"] == 0, row.get("stderr")
    assert row["outcome"] == "hit"
    assert {f["cause"] for f in row["findings"]} == {"offset", "time_delay"}
    for f in row["findings"]:
        assert f["gain"] >= 0.02 and f["holdout_gain"] >= 0.01
