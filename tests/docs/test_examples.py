"""Every example in the README and the docs runs, as written, in CI.

A fenced block is an example when its info string is ``python``, ``ops`` or ``console``
(``text``, ``yaml``, ``json`` ... are shown, not run). Each document runs in a fresh
working folder of its own, in order, where the checkout's ``sergio``, ``scripts``,
``benchmarks`` and ``docs`` folders are linked in (so ``python scripts/...`` works as in
the checkout, and what the examples write lands in the folder):

- ``python``: executed, the document's blocks sharing one namespace;
- ``ops``: a deployment script: loaded into a Session named HARDWARE and run 0.05 s;
- ``console``: each line is a shell command that must exit 0. ``pip install ... &&``
  is dropped (CI installed the project with the README's own command), and a
  ``deployer`` command without ``--duration`` gets ``--duration 1``: SERGIO's test
  trajectories would run 85 s.

An HTML comment on the line before a fence says otherwise: ``<!-- example: write PATH
-->`` writes the block to PATH (a module, a script, a model file) instead of running
it; ``<!-- example: parse -->`` only parses it (a fragment of the language reference,
which needs the rest of a deployment to run); ``<!-- example: skip REASON -->`` shows
it without running it (minutes of CPU).
"""
from __future__ import annotations

import os
import re
import shlex
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
        *sorted(p for p in (ROOT / "docs" / "components").glob("*.md") if p.name != "reference.md")]
RUN = ("python", "ops", "console")
LINKED = ("sergio", "scripts", "benchmarks", "docs")
#: Wall seconds one console command may take (a loaded CI machine included).
TIMEOUT = 300

FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```\s*$", re.M | re.S)
DIRECTIVE = re.compile(r"<!--\s*example:\s*(write|skip|parse)\s*(.*?)\s*-->\s*$")


@dataclass
class Block:
    doc: Path
    line: int
    kind: str
    text: str
    directive: str = ""
    argument: str = ""

    def __str__(self) -> str:
        return f"{self.doc.relative_to(ROOT)}:{self.line}"


def blocks(doc: Path) -> list[Block]:
    """The fenced blocks of ``doc`` with the directive before each."""
    text = doc.read_text()
    out = []
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start()) + 1
        before = text[:m.start()].rstrip("\n").rsplit("\n", 1)[-1]
        d = DIRECTIVE.search(before)
        out.append(Block(doc, line, m.group(1), m.group(2), *(d.groups() if d else ("", ""))))
    return out


def test_every_example_says_what_it_is():
    """A fence without an info string is neither run nor obviously shown: say which."""
    unlabelled = [str(b) for doc in DOCS for b in blocks(doc) if not b.kind]
    assert unlabelled == []


def _folder(tmp_path: Path) -> Path:
    for name in LINKED:
        (tmp_path / name).symlink_to(ROOT / name)
    return tmp_path


def _commands(text: str) -> list[str]:
    lines, joined = [], ""
    for raw in text.splitlines():
        line = raw.rstrip()
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        if line.endswith("\\"):
            joined += line[:-1] + " "
            continue
        lines.append((joined + line).strip())
        joined = ""
    out = []
    for cmd in lines:
        cmd = re.sub(r"^pip install [^&]*&&\s*", "", cmd)
        if cmd.startswith("pip install"):
            continue
        words = shlex.split(cmd, comments=True)
        if words and words[0] == "deployer" and "--duration" not in words and \
                not {"--help", "--version", "--list-scripts", "-i"} & set(words):
            cmd = shlex.join(words + ["--duration", "1"])
        out.append(cmd)
    return out


def _run_console(block: Block, folder: Path) -> None:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(folder)])}
    for cmd in _commands(block.text):
        done = subprocess.run(["bash", "-c", cmd], cwd=folder, env=env, capture_output=True, text=True,
                              timeout=TIMEOUT)
        assert done.returncode == 0, f"{block}: {cmd!r} exited {done.returncode}:\n{done.stderr[-3000:]}"
        assert "Traceback" not in done.stderr, f"{block}: {cmd!r}:\n{done.stderr[-3000:]}"


def _run_ops(block: Block, folder: Path) -> None:
    from deployer import Session
    with Session(name="HARDWARE", out=lambda line: None) as s:
        s.load_text(block.text, str(folder / f"example_{block.line}.ops"))
        s.run(0.05)


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_the_examples_of_a_document_run(doc, tmp_path, monkeypatch):
    todo = [b for b in blocks(doc) if b.kind in RUN or b.directive == "write"]
    if not any(b.kind in RUN and b.directive != "skip" for b in todo):
        pytest.skip("no example to run")
    folder = _folder(tmp_path)
    monkeypatch.chdir(folder)
    monkeypatch.syspath_prepend(str(folder))
    namespace: dict = {"__name__": f"doc_example_{doc.stem}"}
    for b in todo:
        if b.directive == "skip":
            continue
        if b.directive == "write":
            path = folder / b.argument
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(b.text)
            if path.suffix == ".py":          # the folders of a written module are packages
                for parent in path.relative_to(folder).parents:
                    if str(parent) not in (".", "tests"):
                        (folder / parent / "__init__.py").touch()
            continue
        if b.directive == "parse":
            if b.kind == "ops":
                from deployer.script.parser import parse
                parse(b.text, str(b))
            else:
                compile(textwrap.dedent(b.text), str(b), "exec")
            continue
        if b.kind == "python":
            exec(compile(textwrap.dedent(b.text), str(b), "exec"), namespace)
        elif b.kind == "ops":
            _run_ops(b, folder)
        else:
            _run_console(b, folder)
    for name in list(sys.modules):          # modules the examples wrote stay theirs
        module = sys.modules[name]
        if str(getattr(module, "__file__", "") or "").startswith(str(folder)):
            del sys.modules[name]
