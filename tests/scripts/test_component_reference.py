"""scripts/component_reference.py: the generated reference covers every registered type and
the checked-in docs/components/reference.md is what it generates (so the docs never drift)."""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

from importlib.metadata import entry_points

from deployer.core import component_types

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "scripts" / "component_reference.py"
CHECKED_IN = ROOT / "docs" / "components" / "reference.md"


@pytest.fixture(scope="module")
def reference() -> ModuleType:
    spec = importlib.util.spec_from_file_location("component_reference", SCRIPT)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses and friends look their module up by name
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def text(reference: ModuleType) -> str:
    return reference.render()


def library_types() -> dict[str, type]:
    """Registered types from the installed libraries (tests register USER:: types of their own)."""
    packages = {ep.value.split(".")[0] for ep in entry_points(group="deployer.components")}
    types = {n: c for n, c in component_types().items() if c.__module__.split(".")[0] in packages}
    assert {"blocks", "sergio"} <= packages and len(types) >= 40
    return types


def sections(text: str) -> dict[str, str]:
    """The text of each type's section, by type name."""
    out: dict[str, str] = {}
    for chunk in text.split("\n### `")[1:]:
        name, _, body = chunk.partition("`")
        out[name] = body.split("\n## ")[0]
    return out


def test_every_registered_type_has_a_section(text: str) -> None:
    found = sections(text)
    assert set(found) == set(library_types())
    for name in library_types():
        assert f"(#{name.replace('::', '-').lower()})" in text, f"{name} missing from the index"


def test_each_section_lists_the_declared_interface(text: str) -> None:
    found = sections(text)
    problems = []
    for name, cls in library_types().items():
        decl = cls.declarations()
        body = found[name]
        for p in decl["properties"]:
            if f"| `{p.name}`" not in body:
                problems.append(f"{name}: property {p.name}")
        for port in decl["ports"]:
            if f"| `{port.name}` | {'in' if type(port).__name__ == 'Input' else 'out'} | {port.type} |" not in body:
                problems.append(f"{name}: port {port.name}")
        for op_name, _ in decl["operations"]:
            if f" {op_name}(" not in body and f"`{op_name}(" not in body:
                problems.append(f"{name}: operation {op_name}")
    assert not problems, "\n".join(problems)


def test_units_defaults_and_aliases_are_shown(text: str) -> None:
    found = sections(text)
    assert "| `Nj` (alias `NJ`) | int | `0` |" in found["SUPERVISORY::Safety"]
    assert "| `maxConSatTime` | double | `0.0` | s |" in found["SUPERVISORY::Safety"]
    assert "| `ifname` | string | `\"eth0\"` |" in found["soem_master::SoemMasterComponent"]
    assert "`bool AddBodyPart(int nr, string name, bool homeable, bool homingmandatory, bool resettable)`" \
        in found["SUPERVISORY::Supervisor"]
    assert "`in1_ev` (in, doubles, event)" in found["MATH::Addition"]  # made at configure
    assert "`Slave_1004`: `bits` (in, DigitalMsg)" in found["soem_master::SoemMasterComponent"]


def test_the_checked_in_reference_is_up_to_date(text: str) -> None:
    assert CHECKED_IN.exists(), "run: python scripts/component_reference.py"
    assert CHECKED_IN.read_text(encoding="utf-8") == text, (
        "docs/components/reference.md is out of date: run python scripts/component_reference.py")


def test_command_line_writes_and_checks(reference: ModuleType, text: str, tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "reference.md"
    assert reference.main(["--check", "-o", str(out)]) == 1  # missing counts as out of date
    assert reference.main(["-o", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == text
    assert reference.main(["--check", "-o", str(out)]) == 0
    out.write_text(text + "hand edit\n", encoding="utf-8")
    assert reference.main(["--check", "-o", str(out)]) == 1
    assert "out of date" in capsys.readouterr().err
