#!/usr/bin/env bash
# make fly: kite_sim in realtime in the background (its log in out/fly/kite_sim.log), the
# keyboard teleop in this terminal, and, when a joystick is plugged in, kite_joy + kite_teleop
# too (the stick and the keyboard then both command: use one of them). Everything stops with
# the keyboard (x or Ctrl-C).  FLY_ARGS="-p environment.v_ref:=8.9" passes parameters to kite_sim;
# TELEOP_CONFIG picks the stick's mapping (default config/teleop/extreme3dpro.yaml).
set -euo pipefail
BIN=${BIN:-.venv/bin}
mkdir -p out/fly
bag=out/fly/$(date +%Y%m%d-%H%M%S)
pids=()
cleanup() { for p in "${pids[@]}"; do kill -INT "$p" 2>/dev/null || true; done; wait 2>/dev/null || true; }
trap cleanup EXIT

# shellcheck disable=SC2086
"$BIN/kite_sim" --ros-args --params-file config/sim.yaml -p record:="$bag" ${FLY_ARGS:-} \
    > out/fly/kite_sim.log 2>&1 &
pids+=($!)
if "$BIN/kite_joy" --list | grep -q '^/dev/input'; then
    "$BIN/kite_joy" > out/fly/kite_joy.log 2>&1 &
    pids+=($!)
    "$BIN/kite_teleop" --ros-args --params-file "${TELEOP_CONFIG:-config/teleop/extreme3dpro.yaml}" \
        > out/fly/kite_teleop.log 2>&1 &
    pids+=($!)
    echo "joystick found: kite_joy and kite_teleop are running"
fi
echo "starting kite_sim (log: out/fly/kite_sim.log) ..."
for _ in $(seq 100); do grep -q "ready in" out/fly/kite_sim.log && break; sleep 0.3; done
grep "ready in" out/fly/kite_sim.log || { cat out/fly/kite_sim.log; exit 1; }
"$BIN/kite_keyboard"
cleanup; trap - EXIT
echo "flight recorded in $bag: $BIN/kite_plot $bag --out $bag-plots"
