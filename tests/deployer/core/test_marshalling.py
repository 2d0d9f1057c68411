"""Property files: Orocos .cpf XML and YAML, read and written."""
import pytest

from deployer.core import DeployerError, Property, TaskContext
from deployer.marshalling import apply, read_file, write_file

CPF = """<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE properties SYSTEM "cpf.dtd">
<properties>
  <simple name="vector_size" type="long"><description>size</description><value>2</value></simple>
  <simple name="enabled" type="boolean"><value>1</value></simple>
  <simple name="label" type="string"><value>base</value></simple>
  <struct name="gain" type="array">
    <simple name="Element0" type="double"><value>1.5</value></simple>
    <simple name="Element1" type="double"><value>-2</value></simple>
  </struct>
</properties>
"""


class C(TaskContext):
    vector_size = Property("int", 1)
    enabled = Property("bool", False)
    label = Property("string", "")
    gain = Property("array", [0.0])


def test_read_cpf_and_apply(tmp_path):
    p = tmp_path / "c.cpf"
    p.write_text(CPF)
    c = C("c")
    apply(c, read_file(p), create=False, path=p)
    assert c.vector_size == 2 and c.enabled is True and c.label == "base"
    assert c.gain.tolist() == [1.5, -2.0]


def test_round_trip_cpf_and_yaml(tmp_path):
    c = C("c")
    c.gain = c.properties["gain"].decl.initial()
    c.properties["gain"].set([3.0, 4.0])
    for name in ("out.cpf", "out.yaml"):
        write_file(c, tmp_path / name)
        d = C("d")
        apply(d, read_file(tmp_path / name), create=False, path=tmp_path / name)
        assert d.gain.tolist() == [3.0, 4.0] and d.vector_size == 1


def test_update_refuses_unknown_load_creates(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("gian: [1.0]\n")
    with pytest.raises(DeployerError, match="no property 'gian' .*did you mean: gain"):
        apply(C("c"), read_file(p), create=False, path=p)
    c = C("c")
    apply(c, read_file(p), create=True, path=p)
    assert c.property("gian").get().tolist() == [1.0]


def test_bad_files_are_named(tmp_path):
    p = tmp_path / "bad.cpf"
    p.write_text("<properties><simple name='x'")
    with pytest.raises(DeployerError, match=r"bad.cpf:1:\d+: not a valid property file"):
        read_file(p)
    with pytest.raises(DeployerError, match="does not exist"):
        read_file(tmp_path / "missing.cpf")
