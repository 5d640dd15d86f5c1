"""docs/install.md lists what pyproject.toml installs: the runtime dependencies and extras."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def _name(requirement: str) -> str:
    return re.split(r"[\[<>=!~; ]", requirement, maxsplit=1)[0].lower()


def test_the_install_page_names_every_dependency_and_extra() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    page = (ROOT / "docs" / "install.md").read_text()
    sentence = re.split(r"\(the\s+list", page.split("runtime dependencies are", 1)[1])[0]
    listed = set(re.findall(r"`([\w-]+)`", sentence))
    assert listed == {_name(r) for r in project["dependencies"]}
    extras = set(re.findall(r"^\| `([\w-]+)` \|", page, flags=re.M))
    assert extras == set(project["optional-dependencies"])


def test_the_clone_install_says_in_one_line_that_it_needs_cargo(tmp_path: Path) -> None:
    import os
    import subprocess

    command = next(line for line in (ROOT / "README.md").read_text().splitlines()
                   if line.startswith("if command -v cargo"))
    path = os.pathsep.join(d for d in os.environ["PATH"].split(os.pathsep)
                           if d and not (Path(d) / "cargo").exists())
    proc = subprocess.run(["bash", "-c", command], cwd=tmp_path, capture_output=True, text=True,
                          env={**os.environ, "PATH": path}, timeout=30)
    assert proc.returncode != 0 and not (tmp_path / ".venv").exists()
    assert proc.stderr.strip().count("\n") == 0 and "install cargo" in proc.stderr
