#!/usr/bin/env bash
# The one test command: builds what it needs, then runs every test suite.
# Python: the training package's pytest suite, in the environment of scripts/python-env.sh.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
venv=$(bash scripts/python-env.sh)
"$venv/bin/python" -m pytest training/tests -q -p no:cacheprovider "$@"
