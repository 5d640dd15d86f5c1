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
