#!/usr/bin/env bash
# The Python package (attitude-py): builds the wheel in a fresh virtual environment, installs
# it and runs its pytest suite (which runs the Rust replay tool for the bit-identity tests).
# Self-contained: needs python3 (with venv and pip) and the Rust toolchain.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
venv="$root/target/ci-python-venv"
rm -rf "$venv"
python3 -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet maturin pytest numpy
wheels="$root/target/ci-python-wheels"
rm -rf "$wheels"
(cd attitude-py && "$venv/bin/maturin" build --release --out "$wheels")
"$venv/bin/python" -m pip install --quiet "$wheels"/attitude-*.whl
# run from outside the source tree, so `import attitude` is the installed wheel
cd "$root/target"
"$venv/bin/python" -c 'import attitude, sys; print("attitude", attitude.__version__, "from", attitude.__file__, "on Python", sys.version.split()[0])'
"$venv/bin/python" -m pytest -q -p no:cacheprovider "$root/attitude-py/tests"
