#!/usr/bin/env bash
# One entry point for a fresh machine: sets up .venv from requirements.txt, then runs a job.
#   scripts/dev.sh demo    generate the sample, run the main job headless, save out/demo.blend
#   scripts/dev.sh test    ruff + the whole pytest suite on Blender 5.0 (what CI runs first)
#   scripts/dev.sh matrix  the whole suite again on Blender 4.2 LTS, 4.5 LTS and the newest 5.x
#                          (Python 3.13), each in its own venv from requirements/blender-*.txt
#   scripts/dev.sh build   per-platform, per-Python extension zips in dist/ (downloads wheels)
#   scripts/dev.sh gallery render the README's pictures into docs/images/ and rewrite their captions
# Idempotent: the venv is rebuilt only when requirements.txt or pyproject.toml changes (the venv holds
# the checkout as an editable install: the crestline command and crestline.core).
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3.11}
command -v "$PY" >/dev/null 2>&1 || PY=python3
VENV=.venv
stamp="$VENV/.requirements.sha256"
want=$(cat requirements.txt pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -x "$VENV/bin/python" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r requirements.txt
  echo "$want" > "$stamp"
fi
job=${1:-test}
shift || true

# A venv for one requirements/blender-*.txt, rebuilt only when that file changes; its first line
# names the Python ("# python: 3.13"), found on PATH or through pyenv.
find_python() {
  local want=$1 cand
  for cand in "python$want" "$(pyenv root 2>/dev/null)/versions/$(pyenv versions --bare 2>/dev/null | grep -E "^$want(\.|$)" | tail -1)/bin/python$want"; do
    if "$cand" -c 'import sys' >/dev/null 2>&1; then echo "$cand"; return 0; fi
  done
  echo "no Python $want found (install it, e.g. 'pyenv install $want')" >&2
  return 1
}
matrix_venv() {
  local req=$1 name py dir stampv wantv
  name=$(basename "$req" .txt)
  dir=".venv-$name"
  py=$(find_python "$(sed -n 's/^# python: *//p' "$req" | head -1)") || return 1
  stampv="$dir/.requirements.sha256"
  wantv=$(cat "$req" pyproject.toml | sha256sum | cut -d' ' -f1)
  if [ ! -x "$dir/bin/python" ] || [ "$(cat "$stampv" 2>/dev/null)" != "$wantv" ]; then
    rm -rf "$dir"
    "$py" -m venv "$dir"
    "$dir/bin/python" -m pip install --quiet --disable-pip-version-check -r "$req"
    echo "$wantv" > "$stampv"
  fi
  echo "$dir"
}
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
  matrix)
    status=0
    summary=""
    for req in requirements/blender-*.txt; do
      name=$(basename "$req" .txt)
      dir=$(matrix_venv "$req") || { summary+="$name: could not set up"$'\n'; status=1; continue; }
      echo "== $name ($("$dir/bin/python" -c 'import bpy, sys; print("bpy", bpy.app.version_string, "Python", sys.version.split()[0])'))"
      set +e
      "$dir/bin/python" -m pytest -p no:cacheprovider -q "$@" | tee "/tmp/crestline-$name.log" | tail -3
      rc=${PIPESTATUS[0]}
      set -e
      summary+="$name: $(tail -1 "/tmp/crestline-$name.log")"$'\n'
      [ "$rc" -ne 0 ] && status=1
    done
    printf '%s' "$summary"
    exit "$status"
    ;;
  build) exec "$VENV/bin/python" scripts/build.py "$@" ;;
  gallery) exec "$VENV/bin/python" scripts/gallery.py "$@" ;;
  *) echo "usage: scripts/dev.sh {setup|demo|test|matrix|build|gallery}" >&2; exit 2 ;;
esac
