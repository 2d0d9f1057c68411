"""runScript: relative paths, a scope of its own, shared components, errors in the included file."""
from __future__ import annotations

import pytest

from deployer.script import ScriptError


@pytest.fixture
def tree(tmp_path):
    """main.ops in tmp/, including sub/parts.ops (which includes deeper.ops beside it)."""
    (tmp_path / "sub").mkdir()
    (tmp_path / "main.ops").write_text(
        'var int shared = 1\nloadService("HARDWARE", "os")\nos.setenv("ROBOT", "sergio")\n'
        'runScript("sub/parts.ops")\nG.vectorsize = 3\n')
    (tmp_path / "sub" / "parts.ops").write_text(
        '# its own scope: "shared" is unknown here\nvar int local = 2\n'
        'loadComponent("G", "TEST::Gain")\nG.label = os.getenv("ROBOT")\nrunScript("deeper.ops")\n')
    (tmp_path / "sub" / "deeper.ops").write_text("var int local = 3\n")
    return tmp_path


def test_run_script_relative_to_the_calling_script(tree, interp, deployer):
    interp.run_file(tree / "main.ops")
    g = deployer.peers["G"]
    assert g.vectorsize == 3 and g.label == "sergio"  # components and os env are shared
    assert interp.variables["shared"] == 1
    assert "local" not in interp.variables  # the included scripts' variables are their own


def test_included_script_has_its_own_variable_scope(tree, interp):
    (tree / "sub" / "deeper.ops").write_text("var int x = shared + 1\n")
    with pytest.raises(ScriptError) as info:
        interp.run_file(tree / "main.ops")
    err = info.value
    assert err.filename == str(tree / "sub" / "deeper.ops")
    assert (err.line, err.column) == (1, 13)
    assert err.message == "unknown name 'shared'"


def test_errors_in_the_included_file_carry_its_name_line_and_the_include_chain(tree, interp):
    (tree / "sub" / "parts.ops").write_text('var int ok = 1\n\nloadComponent("G", "TEST::Gain"\n')
    with pytest.raises(ScriptError) as info:
        interp.run_file(tree / "main.ops")
    err = info.value
    text = str(err).splitlines()
    assert text[0] == (f"{tree / 'sub' / 'parts.ops'}:3:32: expected ')' to close the call "
                       "opened at 3:14, found end of file")
    assert text[1] == '    loadComponent("G", "TEST::Gain"'
    assert text[-1] == f"  in the script run from {tree / 'main.ops'}:4:1"
    assert err.included_from == [(str(tree / "main.ops"), 4, 1)]


def test_missing_script_is_reported_at_the_call(tree, interp):
    (tree / "main.ops").write_text('\n  runScript("nope.ops")\n')
    with pytest.raises(ScriptError) as info:
        interp.run_file(tree / "main.ops")
    err = info.value
    assert (err.filename, err.line, err.column) == (str(tree / "main.ops"), 2, 3)
    assert err.message.startswith(f"cannot read script {tree / 'nope.ops'}")


def test_a_script_running_itself_is_stopped(tmp_path, interp):
    (tmp_path / "loop.ops").write_text('runScript("loop.ops")\n')
    with pytest.raises(ScriptError, match="runScript nested more than"):
        interp.run_file(tmp_path / "loop.ops")


def test_run_script_from_text_is_relative_to_the_working_directory(tmp_path, interp, monkeypatch):
    (tmp_path / "a.ops").write_text("var int a = 1\n")
    monkeypatch.chdir(tmp_path)
    interp.run_text('runScript("a.ops")')


def test_run_script_argument_must_be_a_string(interp):
    with pytest.raises(ScriptError, match="runScript expects a file name string"):
        interp.run_text("runScript(3)")
