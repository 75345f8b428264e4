# Sourced by scripts/main and scripts/test: create or reuse .venv and install.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${BIPED_PIN_VENV:-$ROOT/.venv}"
PY="${PYTHON:-python3}"
if [ ! -x "$VENV/bin/python" ]; then
  "$PY" -m venv "$VENV"
fi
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
