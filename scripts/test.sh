#!/usr/bin/env bash
# All the tests: the Rust core's own (closed forms, invariants), then the Python suite and the
# examples in the docstrings, against the installed wiperrs.
#
# Works from any shell, activated or not: it uses the project's virtual environment
# (WIPERRS_VENV, default .venv), creating it and installing wiperrs (editable, with the test
# extra) if it is missing, and adding any missing test requirement. Without cargo on PATH
# (wiperrs installed from a wheel) the Rust tests are skipped with a notice.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${WIPERRS_VENV:-.venv}

if [[ ! -x "$venv/bin/python" ]]; then
    echo "test.sh: creating the virtual environment $venv" >&2
    python3 -m venv "$venv"
fi
# shellcheck disable=SC1091
. "$venv/bin/activate"
if ! python -c "import wiperrs._core" 2>/dev/null; then
    if ! command -v cargo >/dev/null; then  # pip would try a rustup download and fail at length
        echo "test.sh: wiperrs is not installed and building it needs Rust: install cargo" \
             "(https://rustup.rs) or pip install the wheel into $venv" >&2
        exit 1
    fi
    echo "test.sh: installing wiperrs into $venv (builds the Rust extension: a few minutes)" >&2
    python -m pip install --quiet --upgrade pip
    python -m pip install --quiet -e ".[test]"
else
    # wiperrs is there (editable or a wheel): add the test extra's requirements, no rebuild.
    mapfile -t requirements < <(python -c 'import tomllib
doc = tomllib.load(open("pyproject.toml", "rb"))
print("\n".join(doc["project"]["optional-dependencies"]["test"]))')
    python -m pip install --quiet "${requirements[@]}"
fi

if command -v cargo >/dev/null; then
    cargo test -p wiperrs-core --profile ci-test
else
    echo "test.sh: cargo is not on PATH: skipping the Rust core's tests" >&2
fi
# --pyargs: the docstring examples of the wiperrs that is installed (editable or a wheel).
python -m pytest --doctest-modules --pyargs wiperrs tests "$@"
