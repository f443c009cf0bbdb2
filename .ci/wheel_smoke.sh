#!/usr/bin/env bash
# The wheel, installed as a user would: built from this tree, installed (not editable) into a
# fresh virtual environment, and run from an empty temporary directory, so nothing of the
# repository is on hand but what the wheel carries. Usage: .ci/wheel_smoke.sh PYTHON
set -euo pipefail
cd "$(dirname "$0")/.."
PY="${1:-python3}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
t0=$SECONDS
"$PY" -m pip wheel -q --no-deps -w "$work/dist" .
# linval is pure Python: one wheel for every platform and Python 3
wheel=("$work"/dist/linval-*.whl)
case "${wheel[0]##*/}" in
*-py3-none-any.whl) echo "wheel smoke: ${wheel[0]##*/}" ;;
*) echo "wheel smoke: ${wheel[0]##*/} is not a py3-none-any wheel"; exit 1 ;;
esac
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install -q "${wheel[0]}"
echo "wheel smoke: built and installed in $((SECONDS - t0)) s"
L="$work/venv/bin/linval"
mkdir "$work/run" && cd "$work/run"
export LINVAL_CACHE_DIR="$work/cache"
unset LINVAL_AIRCRAFT_PATH LINVAL_MODELS
step() { echo "wheel smoke: $*" >&2; "$@"; }
step "$L" --help >/dev/null
"$L" aircraft --json | "$work/venv/bin/python" -c '
import json, sys
rows = {r["name"]: r for r in json.load(sys.stdin)}
for name in ("f104", "cook_f104", "nelson_navion", "fokker100"):
    assert rows[name]["source"] == "jsbsim_models" and "/linval/_data/" in rows[name]["path"], rows[name]
' || { echo "wheel smoke: linval's models are not the packaged copies"; exit 1; }
step "$L" tf f104_example58 >/dev/null
step "$L" validate f104 --altitude 10000 --mach 0.6 --amplitude 0.5deg --duration 5 >/dev/null
step "$L" validate cook_f104 --altitude 5000 --ktas 180.7 --amplitude 0.5deg --duration 5 >/dev/null
step "$L" jsbsim-model nelson_navion --out mine/navion2 >/dev/null
step "$L" aircraft --aircraft-path mine --json | grep -q '"source": "user"'
step "$L" validate navion2 --aircraft-path mine --altitude 5000 --ktas 104.2771 \
  --amplitude 1deg --duration 5 >/dev/null
step "$L" run --example quick --workers 2 --quiet
test -f reports/quick/summary.parquet
echo "wheel smoke: ok"
