#!/bin/sh
# leg_sim campaign --shard K/M, three shards run side by side by GNU parallel and merged
# by leg_sim campaign-merge (inputs in any order), against the same campaign on one
# machine: the summary JSON byte for byte. Also: each shard holds its slice of the runs
# and nothing else, and a merge that lacks a shard or repeats one is refused (exit 2).
#   sh campaign_shards_test.sh LEG_SIM PARALLEL CONFIG
set -eu
leg_sim=$1 parallel=$2 config=$3
dir=$(mktemp -d /tmp/leg_sim_shards_XXXXXX)
trap 'rm -rf "$dir"' EXIT
args="campaign --config $config --runs 5 --jumps 1 --seed 3 --quiet"

"$leg_sim" $args --json "$dir/full.json" > /dev/null
"$parallel" --will-cite --halt now,fail=1 -j 2 \
  "$leg_sim" $args --shard {}/3 --json "$dir/shard{}.json" ">" /dev/null ::: 1 2 3
"$leg_sim" campaign-merge "$dir/shard3.json" "$dir/shard1.json" "$dir/shard2.json" --json "$dir/merged.json" > /dev/null
cmp "$dir/full.json" "$dir/merged.json"

# 5 runs in 3 slices: [0, 1), [1, 3), [3, 5).
runs_of() { grep -o '"run": [0-9]*' "$1" | tr -d '"run: ' | tr '\n' ' '; }
[ "$(runs_of "$dir/shard1.json")" = "0 " ] || { echo "shard 1/3 holds runs $(runs_of "$dir/shard1.json")"; exit 1; }
[ "$(runs_of "$dir/shard2.json")" = "1 2 " ] || { echo "shard 2/3 holds runs $(runs_of "$dir/shard2.json")"; exit 1; }
[ "$(runs_of "$dir/shard3.json")" = "3 4 " ] || { echo "shard 3/3 holds runs $(runs_of "$dir/shard3.json")"; exit 1; }

refused() {
  set +e
  out=$("$leg_sim" campaign-merge "$@" 2>&1)
  rc=$?
  set -e
  [ $rc -eq 2 ] || { echo "merge of $*: exit $rc, expected 2: $out"; exit 1; }
  echo "$out"
}
refused "$dir/shard1.json" "$dir/shard3.json" | grep -q "run 1 of the campaign's 5 runs is in none of the inputs"
refused "$dir/shard1.json" "$dir/shard2.json" "$dir/shard2.json" "$dir/shard3.json" | grep -q "run 1 is also in another input"
echo "shards merged: byte for byte the single run's summary"
