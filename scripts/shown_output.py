"""Compare an output shown in the docs with the output the code prints.

The rule (:func:`mismatch`): the shown text and the printed text agree line by line after
trailing spaces and blank edge lines are dropped and runs of spaces are made one; ``...``
in the shown text stands for any text (as doctest's ELLIPSIS); a number shown with a
decimal point or an exponent matches a printed number within half a unit of its last shown
digit (``0.03929`` matches ``0.039291...``, ``10.0`` matches ``9.999999999999998``, and
``5.1e+09`` matches ``5.06e9``), so the docs show as many digits as they mean; a whole
number matches only its own value.

:func:`unchecked_comments` finds the other way docs show an output: a comment after an
expression statement (``x.sum()  # 10.0 N``, ``print(a)  # True``) that states a value,
which nothing would compare. Such a value belongs in an output block or a ``>>>`` example.
"""

from __future__ import annotations

import ast
import doctest
import io
import math
import re
import tokenize

#: A number as written: optional sign, digits with an optional point, optional exponent.
NUMBER = r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?"
_NUMBER = re.compile(NUMBER)
_TOKENS = re.compile(rf"(\.\.\.|(?<![\w.]){NUMBER}(?![\w]))")
#: A value stated in a comment: a number or a boolean as a word of its own.
_VALUE = re.compile(rf"(?<![\w.\-]){NUMBER}(?![\w/])|\b(?:True|False)\b")


def normalise(text: str) -> str:
    """Trailing spaces off, runs of spaces as one, blank first and last lines dropped."""
    lines = [re.sub(r"[ \t]+", " ", line.rstrip()) for line in text.splitlines()]
    return "\n".join(lines).strip("\n")


def _tolerance(shown: str) -> float | None:
    """Half a unit of the last digit shown; ``None`` for a whole number (exact)."""
    mantissa, _, exponent = shown.lower().partition("e")
    if "." not in mantissa and not exponent:
        return None
    decimals = len(mantissa.split(".", 1)[1]) if "." in mantissa else 0
    return 0.5 * 10.0 ** (int(exponent or 0) - decimals)


def number_matches(shown: str, printed: str) -> bool:
    """Whether ``printed`` is the number ``shown`` to the digits shown."""
    want, got = float(shown), float(printed)
    if math.isnan(want) or math.isnan(got):
        return math.isnan(want) and math.isnan(got)
    tol = _tolerance(shown)
    if tol is None:
        return got == want
    return abs(got - want) <= tol * (1 + 1e-9) + 1e-300


def _pattern(shown: str) -> tuple[re.Pattern[str], list[str]]:
    """A regex for ``shown`` (numbers as groups, ``...`` as any text) and its numbers."""
    parts, numbers = [], []
    for i, piece in enumerate(_TOKENS.split(shown)):
        if i % 2 == 0:
            parts.append(re.escape(piece))
        elif piece == "...":
            parts.append(r".*?")
        else:
            parts.append(f"({NUMBER})")
            numbers.append(piece)
    return re.compile("".join(parts), re.DOTALL), numbers


def mismatch(shown: str, printed: str) -> str | None:
    """``None`` when ``printed`` is what ``shown`` shows (the rule above), else why not."""
    want, got = normalise(shown), normalise(printed)
    pattern, numbers = _pattern(want)
    m = pattern.fullmatch(got)
    if m is None:
        return f"the text differs:\n--- shown\n{want}\n--- printed\n{got}"
    for shown_number, printed_number in zip(numbers, m.groups(), strict=True):
        if not number_matches(shown_number, printed_number):
            return (f"{printed_number} printed where {shown_number} is shown:\n--- shown\n"
                    f"{want}\n--- printed\n{got}")
    return None


class ShownOutputChecker(doctest.OutputChecker):
    """doctest's checker with :func:`mismatch`'s rule, for ``>>>`` blocks."""

    def check_output(self, want: str, got: str, optionflags: int) -> bool:
        return mismatch(want, got) is None


def run_doctest(text: str, name: str) -> tuple[int, str]:
    """Run the ``>>>`` examples of ``text`` in one namespace; (failures, report)."""
    test = doctest.DocTestParser().get_doctest(text, {"__name__": "__main__"}, name, name, 0)
    out = io.StringIO()
    runner = doctest.DocTestRunner(checker=ShownOutputChecker(), verbose=False)
    runner.run(test, out=out.write)
    return runner.failures, out.getvalue()


def _comments(code: str) -> dict[int, str]:
    """The comment text on each line of ``code`` (1-based line numbers)."""
    found = {}
    for tok in tokenize.generate_tokens(io.StringIO(code).readline):
        if tok.type == tokenize.COMMENT:
            found[tok.start[0]] = tok.string.lstrip("#").strip()
    return found


def unchecked_comments(code: str) -> list[tuple[int, str]]:
    """(line, comment) of each expression statement whose comment states a value."""
    comments = _comments(code)
    found = []
    for node in ast.walk(ast.parse(code)):
        if isinstance(node, ast.Expr) and not isinstance(node.value, ast.Constant):
            last = node.end_lineno or node.lineno
            comment = comments.get(last, "")
            if _VALUE.search(comment):
                found.append((last, comment))
    return sorted(found)
