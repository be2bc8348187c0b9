#!/usr/bin/env bash
# Prints the path of the training virtual environment, creating it when missing.
# It lives outside the clone (torch from PyPI is ~6 GB) and is keyed by the requirements' hash,
# so a changed requirements file builds a fresh environment and CI clones reuse the cached one.
# The lint tools (training/requirements-dev.txt) go into the same environment under a marker of
# their own file's hash: changing them reinstalls only them.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
requirements="$root/training/requirements.txt"
key=$(sha256sum "$requirements" | cut -c1-16)
venv="${TAILORME_VENV_ROOT:-$HOME/.cache/tailorme}/venv-$key"
if [ ! -x "$venv/bin/python" ] || [ ! -f "$venv/.complete" ]; then
  echo "python-env: creating $venv (first time only, several minutes)" >&2
  rm -rf "$venv"
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --upgrade pip >&2
  "$venv/bin/pip" install --quiet -r "$requirements" >&2
  touch "$venv/.complete"
fi
dev_requirements="$root/training/requirements-dev.txt"
dev_marker="$venv/.dev-$(sha256sum "$dev_requirements" | cut -c1-16)"
if [ ! -f "$dev_marker" ]; then
  echo "python-env: installing the lint tools into $venv" >&2
  "$venv/bin/pip" install --quiet -r "$dev_requirements" >&2
  rm -f "$venv"/.dev-*
  touch "$dev_marker"
fi
echo "$venv"
