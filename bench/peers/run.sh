#!/usr/bin/env bash
# Peer benchmark: MuJoCo's mj_step on the testbed's cell beside our plants (bench/peers/README.md).
# Makes (or reuses) a venv with mujoco 4.x, Pinocchio and numpy in target/peers-venv, builds the
# spring plugin into target/peers/, then runs peers.py with the arguments given
# (--rounds, --steps, --cases, --episode; see `bench/peers/run.sh --help`).
# `bench/peers/run.sh drift` prints how long the held rest lasts in MuJoCo instead.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT=$PWD
VENV=${PEERS_VENV:-$ROOT/target/peers-venv}
OUT=$ROOT/target/peers
PY=${PYTHON:-python3}

if ! "$VENV/bin/python" -c 'import mujoco, pinocchio, numpy; assert mujoco.__version__.startswith("4.")' 2>/dev/null; then
  echo "peers: setting up $VENV" >&2
  [ -x "$VENV/bin/python" ] || "$PY" -m venv "$VENV"
  "$VENV/bin/pip" install --quiet --upgrade pip
  "$VENV/bin/pip" install --quiet 'mujoco>=4,<5' 'pin>=3' numpy
fi

# The compliant object's spring as a MuJoCo passive-force plugin, built against the wheel's headers.
MJ=$("$VENV/bin/python" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')
LIB=$(cd "$MJ" && ls libmujoco.so.* | head -n 1)
mkdir -p "$OUT"
SO=$OUT/libtestbed_spring.so
SRC=bench/peers/spring_plugin.c
if [ ! -f "$SO" ] || [ "$SRC" -nt "$SO" ] || [ "$MJ/$LIB" -nt "$SO" ]; then
  echo "peers: building $SO" >&2
  ${CC:-cc} -O2 -shared -fPIC -Wall -I"$MJ/include" -o "$SO" "$SRC" \
    -L"$MJ" -l:"$LIB" -Wl,-rpath,"$MJ"
fi

# The binary the run will use: --bin's (relative to the repository root, as the Python takes it),
# else target/release/run-scenario, built with cargo if it is missing.
BIN=target/release/run-scenario
prev=
for a in "$@"; do
  case $prev in --bin) BIN=$a ;; esac
  case $a in --bin=*) BIN=${a#--bin=} ;; esac
  prev=$a
done
if [ ! -x "$BIN" ]; then
  if [ "$BIN" != target/release/run-scenario ]; then
    echo "peers: --bin $BIN: no such executable" >&2
    exit 2
  fi
  echo "peers: building run-scenario" >&2
  cargo build --release --bin run-scenario
fi

if [ "${1:-}" = drift ]; then
  shift
  exec "$VENV/bin/python" bench/peers/drift.py --plugin "$SO" "$@"
fi
exec "$VENV/bin/python" bench/peers/peers.py --plugin "$SO" "$@"
