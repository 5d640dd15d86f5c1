"""The docs' shown outputs are compared with what their blocks print (scripts/shown_output.py,
scripts/readme_blocks.py): the rule, and a page whose shown output is wrong failing the run."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[2] / "scripts"
sys.path.insert(0, str(SCRIPTS))

from shown_output import mismatch, run_doctest, unchecked_comments  # noqa: E402


@pytest.mark.parametrize(("shown", "printed"), [
    ("10.0 N", "9.999999999999998 N"),
    ("0.03929 -> 0.004936", "0.039291 -> 0.0049363"),
    ("5.1e+09", "5.06e9"),
    ("(2201, 308)", "(2201, 308)\n"),
    ("a ... z", "a b\nc z"),
    ("x  1.5\n\n", "x 1.5   "),
])
def test_what_matches(shown: str, printed: str) -> None:
    assert mismatch(shown, printed) is None


@pytest.mark.parametrize(("shown", "printed"), [
    ("15.0 N", "10.0 N"),            # the guide/results.md
    ("0.03929", "0.03940"),          # beyond the digits shown
    ("308", "616"),                  # whole numbers exactly
    ("308", "308.4"),
    ("CV 3.9 % -> 0.5 %", "0.03929 -> 0.004936"),
    ("True", "False"),
])
def test_what_does_not(shown: str, printed: str) -> None:
    assert mismatch(shown, printed) is not None


def test_doctest_blocks_use_the_same_rule() -> None:
    assert run_doctest(">>> 0.1 + 0.2\n0.3\n", "ok")[0] == 0
    failures, report = run_doctest(">>> 2 * 154\n616\n", "bad")
    assert failures == 1 and "616" in report


def test_a_value_in_a_comment_is_found_where_nothing_checks_it() -> None:
    code = ("import math\nx = math.pi  # 3.14 (an input: fine)\nprint(x)  # 3.14\n"
            "x * 2  # 6.28 rad\nprint(x)  # the angle (rad), 1/s, netCDF-4\n")
    assert unchecked_comments(code) == [(3, "3.14"), (4, "6.28 rad")]


def _run(tmp_path: Path, page: str) -> subprocess.CompletedProcess[str]:
    path = tmp_path / "page.md"
    path.write_text(page, encoding="utf-8")
    return subprocess.run([sys.executable, str(SCRIPTS / "readme_blocks.py"), str(path)],
                          capture_output=True, text=True, timeout=60)


def test_a_page_passes_with_its_true_output_and_fails_with_a_false_one(tmp_path: Path) -> None:
    block = "```python\nprint(round(2 / 3, 4), 'N')\n```\n\n<!-- output -->\n```text\n{}\n```\n"
    assert _run(tmp_path, block.format("0.6667 N")).returncode == 0
    bad = _run(tmp_path, block.format("0.6 N"))
    assert bad.returncode != 0 and "0.6667 printed where 0.6 is shown" in bad.stderr
    commented = _run(tmp_path, "```python\nprint(2 * 5)  # 10\n```\n")
    assert commented.returncode != 0 and "states a value nothing checks" in commented.stderr
    doctest = _run(tmp_path, "```python\n>>> 2 * 154\n616\n```\n")
    assert doctest.returncode != 0


def test_update_keeps_a_shown_ellipsis_that_still_matches() -> None:
    from readme_blocks import keep_ellipses

    assert keep_ellipses("a 1\nisa ...\n", "a 2\nisa avx2\n") == "a 2\nisa ...\n"
    assert keep_ellipses("a 1\n", "a 2\nb 3\n") == "a 2\nb 3\n"
