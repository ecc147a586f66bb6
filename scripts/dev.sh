#!/usr/bin/env bash
# One entry point for a fresh machine: sets up .venv from requirements.txt, then runs a job.
#   scripts/dev.sh demo    generate the sample, run the main job headless, save out/demo.blend
#   scripts/dev.sh test    ruff + the whole pytest suite (what CI runs)
#   scripts/dev.sh build   per-platform extension zips in dist/ (downloads wheels)
# Idempotent: the venv is rebuilt only when requirements.txt changes.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null 2>&1 || PY=python3
VENV=.venv
stamp="$VENV/.requirements.sha256"
want=$(sha256sum requirements.txt | cut -d' ' -f1)
if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r requirements.txt
  echo "$want" > "$stamp"
fi
job=${1:-test}
shift || true
case "$job" in
  setup) ;;
  demo)  exec "$VENV/bin/python" scripts/demo.py "$@" ;;
  test)
    "$VENV/bin/ruff" check .
    set +e
    "$VENV/bin/python" -m pytest "$@"
    rc=$?
    set -e
    # pytest exits 5 when it collected no test: that is a failure here.
    [ "$rc" -eq 5 ] && echo "no tests were collected" >&2
    exit "$rc"
    ;;
  build) exec "$VENV/bin/python" scripts/build.py "$@" ;;
  *) echo "usage: scripts/dev.sh {setup|demo|test|build}" >&2; exit 2 ;;
esac
