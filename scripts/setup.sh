#!/usr/bin/env bash
# Create .venv/ in the repository root and install the project with its dev tools.
# torch is pinned and installed first (a CPU wheel of 2.13.0), so stable-baselines3 keeps it;
# the other numerically relevant packages are held at the exact versions of constraints.txt.
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
  "$PYTHON" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --upgrade pip
.venv/bin/python -m pip install --quiet "torch==2.13.0"
.venv/bin/python -m pip install --quiet -e ".[dev]" -c constraints.txt
echo "setup: .venv ready ($(.venv/bin/python --version))"
