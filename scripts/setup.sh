#!/usr/bin/env bash
# Idempotent set-up of a fresh checkout: Debian packages the tests need (when missing),
# a virtualenv in .venv and an editable install of planefx with its test extra.
set -euo pipefail
cd "$(dirname "$0")/.."

need=()
command -v Xvfb >/dev/null 2>&1 || need+=(xvfb)
command -v xwd >/dev/null 2>&1 || need+=(x11-apps)
command -v xdotool >/dev/null 2>&1 || need+=(xdotool)
[ -x /usr/bin/convert ] || need+=(imagemagick)
command -v "${CC:-cc}" >/dev/null 2>&1 || need+=(gcc)  # the culling's compiled kernel
[ -e /usr/lib/x86_64-linux-gnu/libEGL_mesa.so.0 ] || [ -e /usr/lib/aarch64-linux-gnu/libEGL_mesa.so.0 ] \
  || need+=(libegl1 libegl-mesa0 libgl1-mesa-dri libopengl0)
if [ ${#need[@]} -gt 0 ]; then
  if command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "setup: installing Debian packages: ${need[*]}" >&2
    apt-get update -qq >/dev/null
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
  else
    echo "setup: missing Debian packages (install them): ${need[*]}" >&2
  fi
fi

if [ ! -x .venv/bin/python ]; then
  echo "setup: creating .venv" >&2
  python3 -m venv .venv
fi
stamp=.venv/.planefx-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
  echo "setup: installing planefx and its dependencies into .venv" >&2
  if ! .venv/bin/python -m pip install -q -e '.[test]' >.venv/pip.log 2>&1; then
    tail -n 30 .venv/pip.log >&2
    echo "setup: pip install failed (whole log: .venv/pip.log)" >&2
    exit 1
  fi
  touch "$stamp"
fi
