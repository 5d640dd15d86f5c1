"""scripts/check_api_docs.py: every public name needs a rendered entry in the site's
inventory (mkdocs --strict does not warn about a missing one)."""

from __future__ import annotations

import sys
import zlib
from pathlib import Path

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))

from check_api_docs import inventory, missing, required  # noqa: E402


def _write(path: Path, names: list[str]) -> Path:
    body = "".join(f"{n} py:function 1 api/#{n} -\n" for n in names)
    path.write_bytes(b"# Sphinx inventory version 2\n# Project: x\n# Version: 0\n"
                     b"# The remainder of this file is compressed using zlib.\n"
                     + zlib.compress(body.encode()))
    return path


def test_a_complete_inventory_passes_and_each_gap_is_named(tmp_path: Path) -> None:
    every = sorted({p for p, _ in required()})
    # The functions sharing their submodule's name count where they are defined.
    every = [n for n in every if n not in ("wiperrs.chatter.onset", "wiperrs.__version__")]
    names = inventory(_write(tmp_path / "objects.inv", [*every, "wiperrs.chatter.onset.onset"]))
    assert missing(names) == []
    names.discard("wiperrs.chatter.onset.onset")
    names.discard("wiperrs.FrictionLaw")
    assert missing(names) == ["wiperrs.FrictionLaw", "wiperrs.chatter.onset"]


def test_the_required_names_cover_all_and_the_subpackages() -> None:
    paths = {p for p, _ in required()}
    assert {"wiperrs.validity", "wiperrs.FrictionLaw", "wiperrs.chatter.analyse",
            "wiperrs.chatter.map", "wiperrs.study.run_demo",
            "wiperrs.analysis.spectrum"} <= paths
