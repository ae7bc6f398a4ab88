#!/usr/bin/env bash
# The Python package as docs/python.md installs it (a step of .ci/run; it compiles the libraries once more, so it
# is not a ctest test): a clean virtual environment of Debian's Python with its packages visible, then
# `pip install --no-build-isolation .` offline (--no-index: nothing fetched), then in another folder `import tava`,
# tava.simulate, the stubs and py.typed installed beside the module.
#
#   tests/install/python_venv_test.sh [PYTHON]     (default /usr/bin/python3)
set -euo pipefail
PY=${1:-/usr/bin/python3}
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
W=$(mktemp -d /tmp/tava-venv.XXXXXX)
trap 'rm -rf "$W"' EXIT
"$PY" -m venv --system-site-packages "$W/venv"
(cd "$ROOT" && "$W/venv/bin/python" -m pip install --no-build-isolation --no-index --no-cache-dir . >"$W/pip.log" 2>&1) ||
  { tail -n 40 "$W/pip.log"; echo "python_venv_test: FAIL: pip install"; exit 1; }
cd "$W"
"$W/venv/bin/python" - <<'CHECK'
import os, sys
import tava
site = os.path.dirname(tava.__file__)
assert site.startswith(sys.prefix), (site, sys.prefix)  # the venv's copy, not a build folder
for f in ("py.typed", "__init__.pyi", "_tava.pyi", "_build.py"):
    assert os.path.isfile(os.path.join(site, f)), f
runs = tava.simulate("exp2", participants=3, seed=1)
assert len(runs.missions) == 9 and len(runs.trials) == 9 * 40, runs
print(f"python_venv_test: tava {tava.__version__} in {site}: {runs}")
CHECK
echo "python_venv_test: 1 passed, 0 failed"
