# Sourced by scripts/main and scripts/test: create or reuse .venv and install.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${BIPED_PIN_VENV:-$ROOT/.venv}"
PY="${PYTHON:-python3}"
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
# pip runs only when the install is not current: the project file, the extras or the
# Python changed since the last install into this .venv (an editable install follows
# source edits by itself), or biped_pin does not import.
_install_stamp="$VENV/.biped-pin-install-${EXTRAS//[^a-z]/_}.stamp"
_install_key="$(sha256sum "$ROOT/pyproject.toml" | cut -d' ' -f1) $EXTRAS $("$VENV/bin/python" -c 'import sys; print(sys.version)')"
if [ "$(cat "$_install_stamp" 2>/dev/null)" != "$_install_key" ] || ! "$VENV/bin/python" -c "import biped_pin" 2>/dev/null; then
  rm -f "$_install_stamp"
  _log="$(mktemp)"
  if ! { "$VENV/bin/python" -m pip install --disable-pip-version-check --upgrade pip \
         && "$VENV/bin/python" -m pip install --disable-pip-version-check -e "$ROOT$EXTRAS"; } >"$_log" 2>&1; then
    cat "$_log" >&2
    rm -f "$_log"
    echo "installing biped-pin into $VENV failed (the pip output is above)" >&2
    exit 1
  fi
  rm -f "$_log"
  "$VENV/bin/python" -c "import biped_pin" >/dev/null
  echo "$_install_key" >"$_install_stamp"
fi

# The compiled simulation loops (native/: C++ on the pin wheel's libpinocchio and the mujoco
# wheel's libmujoco, and DAQP from its sources on PyPI; about 4 minutes to build). They are
# built against the pin and mujoco installed above (no build isolation, so they are the
# same), and rebuilt only when their sources or those versions change. Without a C++
# compiler the walks run the Python loop.
_native_stamp="$VENV/.biped-pin-native.stamp"
_native_key="$(cat "$ROOT"/native/pyproject.toml "$ROOT"/native/CMakeLists.txt "$ROOT"/native/src/* \
  "$ROOT"/native/biped_pin_native/* | sha256sum | cut -d' ' -f1) $("$VENV/bin/python" -c 'import pinocchio, mujoco; print(pinocchio.__version__, mujoco.__version__)')"
if [ "$(cat "$_native_stamp" 2>/dev/null)" != "$_native_key" ]; then
  if ! command -v c++ >/dev/null && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "installing g++ for the compiled simulation loop" >&2
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq g++) >/dev/null
  fi
  if command -v c++ >/dev/null; then
    echo "building the compiled simulation loops (native/, about 3 minutes)" >&2
    _log="$(mktemp)"
    if { "$VENV/bin/python" -m pip install --disable-pip-version-check "scikit-build-core>=0.10" "nanobind>=2.4" \
           "cmake>=3.18" ninja cmeel cmeel-eigen cmeel-urdfdom-headers \
         && "$VENV/bin/python" -m pip install --disable-pip-version-check --no-build-isolation "$ROOT/native"; } \
         >"$_log" 2>&1; then
      echo "$_native_key" >"$_native_stamp"
    elif [ "${NATIVE_REQUIRED:-0}" = 1 ]; then
      cat "$_log" >&2
      echo "building native/ failed (the output is above)" >&2
      rm -f "$_log"
      exit 1
    else
      tail -n 20 "$_log" >&2
      echo "building native/ failed (the end of its output is above): the walks run the Python loop" >&2
    fi
    rm -f "$_log"
  elif [ "${NATIVE_REQUIRED:-0}" = 1 ]; then
    echo "no C++ compiler, and the tests need the compiled loop: install g++" >&2
    exit 1
  else
    echo "no C++ compiler: the walks run the Python simulation loop (install g++ for the compiled one)" >&2
  fi
fi
