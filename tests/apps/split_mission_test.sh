#!/usr/bin/env bash
# The mission split across a robot and a base station that really talk over a network: two
# network namespaces joined by a veth pair, so DDS traffic leaves one network stack and enters
# the other (multicast discovery included). `vantage explore --role robot` runs in one,
# `--role base --out DIR` in the other, on perch_office at --real-time-factor 3.
#
#   split_mission_test.sh VANTAGE_CLI [--cut S] [--loss PCT] [--budget-s S] [--keep DIR]
#
# --cut S cuts the link (ip link set down) for S seconds of wall time in the middle of the
# mission. --loss PCT drops that share of the packets each way for the whole mission (nftables
# `numgen random` on the robot's side of the veth; the kernel has no netem). The test checks that both processes exit 0 by themselves, that the base wrote the
# run folder with panoramas and no collision, that every panorama the robot captured reached
# the base, and that the base's angle grid equals the robot's. It prints the bytes that crossed
# the link each way per simulated minute and, with --cut, how long after the link came back the
# robot's clock reached the base again. Needs root (ip netns); exits 77 (skipped) otherwise.
set -euo pipefail

cli=$1
shift
cut_s=0
loss=0
budget_s=300
keep=""
while (($#)); do
  case $1 in
    --cut) cut_s=$2; shift 2 ;;
    --loss) loss=$2; shift 2 ;;
    --budget-s) budget_s=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done

skip() { echo "SKIPPED: $*"; exit 77; }
calc() { awk "BEGIN { print $1 }"; }
[[ $(id -u) -eq 0 ]] || skip "needs root for ip netns"
command -v ip >/dev/null || skip "no ip (iproute2)"

tag=$$
robot_ns=vantage_robot_$tag
base_ns=vantage_base_$tag
robot_if=vr$tag
base_if=vb$tag
work=$(mktemp -d "${TMPDIR:-/tmp}/vantage_split_XXXXXX")
pids=()

cleanup() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  sleep 0.5
  for pid in "${pids[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  ip netns del "$robot_ns" 2>/dev/null || true
  ip netns del "$base_ns" 2>/dev/null || true
  if [[ -n $keep ]]; then
    mkdir -p "$keep" && cp -r "$work"/. "$keep"/
  fi
  rm -rf "$work"
}
trap cleanup EXIT

ip netns add "$robot_ns" 2>/dev/null || skip "ip netns add is not permitted here"
ip netns add "$base_ns"
ip link add "$robot_if" type veth peer name "$base_if"
ip link set "$robot_if" netns "$robot_ns"
ip link set "$base_if" netns "$base_ns"
# Addresses inside the test's own namespaces only.
ip -n "$robot_ns" addr add 10.231.0.1/24 dev "$robot_if"
ip -n "$base_ns" addr add 10.231.0.2/24 dev "$base_if"
for pair in "$robot_ns:$robot_if" "$base_ns:$base_if"; do
  ns=${pair%%:*}
  dev=${pair##*:}
  ip -n "$ns" link set lo up
  ip -n "$ns" link set "$dev" up
  # DDS discovery is multicast (SPDP, 239.255.0.1).
  ip -n "$ns" route add 224.0.0.0/4 dev "$dev"
done

if ((loss > 0)); then
  command -v nft >/dev/null || skip "no nft (nftables) for --loss"
  ip netns exec "$robot_ns" nft -f - <<EOF
table inet vantage_loss {
  chain out { type filter hook output priority 0; oifname "$robot_if" numgen random mod 100 < $loss drop; }
  chain in { type filter hook input priority 0; iifname "$robot_if" numgen random mod 100 < $loss drop; }
}
EOF
  echo "dropping $loss% of the packets each way"
fi

counter() { ip netns exec "$robot_ns" cat "/sys/class/net/$robot_if/statistics/$1"; }
tx0=$(counter tx_bytes)
rx0=$(counter rx_bytes)

mission=(--world perch_office --trial 1 --planner csqmi --seed 1 --budget-s "$budget_s")
export ROS_DOMAIN_ID=${ROS_DOMAIN_ID:-42}
unset ROS_LOCALHOST_ONLY
ip netns exec "$base_ns" "$cli" explore --role base "${mission[@]}" --out "$work/base" \
  >"$work/base.log" 2>&1 &
pids+=($!)
base_pid=$!
ip netns exec "$robot_ns" "$cli" explore --role robot "${mission[@]}" --real-time-factor 3 \
  --out "$work/robot" >"$work/robot.log" 2>&1 &
pids+=($!)
robot_pid=$!
start=$(date +%s.%N)

# The mission takes budget_s / 3 seconds of wall time; the cut goes in its middle.
if ((cut_s > 0)); then
  sleep "$(calc "$budget_s / 6")"
  echo "cutting the link for $cut_s s"
  ip -n "$robot_ns" link set "$robot_if" down
  sleep "$cut_s"
  ip -n "$robot_ns" link set "$robot_if" up
  ip -n "$robot_ns" route replace 224.0.0.0/4 dev "$robot_if"
  echo "link back"
fi

limit=$(calc "int($budget_s / 3 + 240)")
wait_exit() {
  local pid=$1 name=$2 waited=0
  while kill -0 "$pid" 2>/dev/null; do
    sleep 1
    waited=$((waited + 1))
    if ((waited > limit)); then
      echo "FAIL: the $name did not exit within $limit s"
      tail -20 "$work/$name.log"
      return 1
    fi
  done
  wait "$pid"
}
status=0
wait_exit "$base_pid" base || status=$?
base_rc=$status
status=0
wait_exit "$robot_pid" robot || status=$?
robot_rc=$status
wall=$(calc "$(date +%s.%N) - $start")
tx=$(($(counter tx_bytes) - tx0))
rx=$(($(counter rx_bytes) - rx0))

fail() {
  echo "FAIL: $*"
  echo "--- base.log (tail)"; tail -30 "$work/base.log"
  echo "--- robot.log (tail)"; tail -30 "$work/robot.log"
  exit 1
}
((base_rc == 0)) || fail "the base exited with $base_rc"
((robot_rc == 0)) || fail "the robot exited with $robot_rc"
summary=$work/base/summary.json
[[ -f $summary ]] || fail "the base wrote no summary.json"
# A top-level figure of summary.json (one "key": value per line).
field() { sed -n "s/^  \"$1\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$summary" | head -1; }
panoramas=$(field panoramas)
collisions=$(field collisions)
stop=$(field stop_reason)
sim_s=$(field sim_time_s)
found="$(field objects_detected) of $(field objects_in_world)"
echo "base: $stop after $sim_s s simulated, $panoramas panoramas, $collisions collisions," \
  "objects found: $found"
((panoramas >= 2)) || fail "only $panoramas panoramas"
((collisions == 0)) || fail "$collisions collisions"
[[ $stop != link_lost && $stop != interrupted && $stop != tool_time_limit ]] ||
  fail "the mission stopped on $stop"
robot_files=$(ls "$work/robot" | grep -c '^panorama_[0-9]*_rgb.png$' || true)
base_files=$(ls "$work/base" | grep -c '^panorama_[0-9]*_rgb.png$' || true)
((robot_files == base_files)) ||
  fail "the robot captured $robot_files panoramas, the base received $base_files"
((base_files == panoramas)) || fail "$base_files panorama files for $panoramas panoramas"
cmp -s "$work/robot/angle_grid.pgm" "$work/base/angle_grid.pgm" ||
  fail "the base's angle grid differs from the robot's"

printf 'link: robot -> base %.0f bytes per simulated minute, base -> robot %.0f (%.0f s wall)\n' \
  "$(calc "$tx * 60 / $sim_s")" "$(calc "$rx * 60 / $sim_s")" "$wall"
# Goal latency: from the base's decision to the robot's navigator taking the goal (both logs
# carry the same host's wall clock).
awk -F'[][]' '
  FNR == NR && /mission: decision [0-9]+: goal \(/ {
    match($0, /goal \([-0-9.]+, [-0-9.]+\)/); sent[substr($0, RSTART, RLENGTH)] = $4; next }
  FNR != NR && /\[navigator\]: goal [0-9]+ \(/ {
    match($0, /\([-0-9.]+, [-0-9.]+\)/); key = "goal " substr($0, RSTART, RLENGTH)
    if (key in sent) { d = $4 - sent[key]; n++; sum += d; if (d > max) max = d } }
  END { if (n) printf "goal latency: %d goals, mean %.1f ms, max %.1f ms\n", n, 1000 * sum / n, 1000 * max }
' "$work/base.log" "$work/robot.log"
for side in robot base; do
  awk '/^written to DDS/ { on = 1 } on && !/^(written| )/ { on = 0 } on' "$work/$side.log"
done
if ((cut_s > 0)); then
  silence=$(grep -o 'clock back after [0-9.]* s' "$work/base.log" | tail -1 | grep -o '[0-9.]*' ||
    true)
  [[ -n $silence ]] || fail "the base never saw the robot's clock stop and come back"
  printf 'recovery: the robot'"'"'s clock reached the base %.2f s after the link came back\n' \
    "$(calc "$silence - $cut_s")"
fi
echo "PASS"
