"""Component names are script text: validated as a script could use them, and never
compiled into code (the fused schedule once put them into generated source)."""
from __future__ import annotations

import os

import pytest
from hypothesis import given, settings, strategies as st
from budget import examples

from deployer import Session
from deployer.core.errors import DeployerError
from deployer.deployment import check_name


@pytest.mark.parametrize("name, words", [
    ("", "non-empty"), ("a b", "a space"), ("a.b", "a dot"), ('a"b', "a quote"),
    ("x\nimport os", "control character '\\n'"), ("tab\there", "control character '\\t'"),
    ("bell\x07", "the character '\\x07'"),
])
def test_names_a_script_could_not_use_are_refused(name, words):
    with pytest.raises(DeployerError) as info:
        check_name(name)
    assert words in str(info.value)


@pytest.mark.parametrize("name", ["BASE_Safety", "Slave-1001", "Sicherheit", "a1", "HARDWARE"])
def test_ordinary_names_are_accepted(name):
    check_name(name)


CANARY = "names_ran_code.txt"


@settings(max_examples=examples(200), deadline=None)
@given(st.text(min_size=0, max_size=40))
def test_any_name_is_refused_or_runs_as_data(tmp_path_factory, name):
    folder = tmp_path_factory.mktemp("names")
    payload = f"x\nimport os; os.system('touch {folder / CANARY}')\n"
    for candidate in (name, name + payload):
        with Session() as s:
            try:
                s.deployer.load_component(candidate, "SOURCES::ConstantSignal")
            except DeployerError:
                continue
            s.deployer.set_activity(candidate, 0.001)   # periodic: the fused schedule runs it
            comp = s.component(candidate)
            comp.property("vector_size").set(1)
            comp.property("value").set([2.0])
            assert comp.configure() and comp.start()
            s.run(0.003)
            assert comp.port("out").last.tolist() == [2.0]
    assert not os.path.exists(folder / CANARY)
