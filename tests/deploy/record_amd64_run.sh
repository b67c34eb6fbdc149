#!/bin/sh
# Records a real run on amd64 for the arm64 replay check: the amd64 firmware_app jumps
# the simulated leg (leg_sim serve, lock-step over socketcand on 127.0.0.1) and its CSV
# log is copied to OUT_DIR/run.csv.
#   record_amd64_run.sh LEG_SIM FIRMWARE_APP CONFIG_DIR OUT_DIR JUMPS
set -eu
leg_sim=$1 firmware_app=$2 config_dir=$3 out=$4 jumps=$5
rm -rf "$out"
mkdir -p "$out/logs"
"$leg_sim" serve --config "$config_dir/awesome_leg.yaml" --socketcand 0 \
  --firmware-config "$config_dir/firmware.yaml" >"$out/serve.out" 2>"$out/serve.err" &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
# Port 0: the server prints the port it got, then waits for its client (30 s at most).
port=""
i=0
while [ -z "$port" ] && [ $i -lt 300 ]; do
  port=$(sed -n 's/.*listening on 127\.0\.0\.1:\([0-9][0-9]*\).*/\1/p' "$out/serve.out")
  [ -n "$port" ] || sleep 0.1
  i=$((i + 1))
done
if [ -z "$port" ]; then
  echo "record_amd64_run: leg_sim serve printed no port:" >&2
  cat "$out/serve.err" >&2
  exit 1
fi
"$firmware_app" --config "$config_dir/firmware.yaml" --transport "socketcand:127.0.0.1:$port:can0" \
  --jumps "$jumps" --log-dir "$out/logs"
wait $server
trap - EXIT
set -- "$out"/logs/firmware_*.csv
if [ $# -ne 1 ] || [ ! -f "$1" ]; then
  echo "record_amd64_run: expected one firmware_*.csv in $out/logs" >&2
  exit 1
fi
cp "$1" "$out/run.csv"
echo "record_amd64_run: $(wc -l <"$out/run.csv") lines in $out/run.csv"
