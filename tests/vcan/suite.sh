#!/bin/sh
# The CAN suite, inside the VM of tests/vcan/run.sh (busybox sh, vcan0 up,
# gwn, candump, cansend, cangen on PATH, plans at /plans). Each case runs
# gwn run against gwn gripper-sim (or a gripper played with cansend) on
# vcan0 and checks the outcome against docs/can-protocol.md; the last
# uploads a 10 KiB plan (gwn upload --can into gwn controller). Every process
# is bounded by timeout, so nothing hangs. Exits non-zero if a case failed.
set -u
bus=vcan0
task=/plans/squeeze-sensing.toml
plan=/plans/squeeze-sensing.gwn
passed=0
failed=0
ok() { passed=$((passed + 1)); echo "vcan: ok   $*"; }
bad() { failed=$((failed + 1)); echo "vcan: FAIL $*"; }

# A top-level field of a pretty-printed JSON report (strings unquoted).
field() { sed -n "s/^  \"$1\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$2"; }
# The name of the fault in a gwn run report ("none" if it has none).
fault_of() {
  if grep -q '^  "fault": null' "$1"; then echo none; else
    sed -n '/^  "fault": {/,/}/s/.*"name": "\(.*\)".*/\1/p' "$1"
  fi
}
# Whether two angles (degrees) agree modulo a period within 0.05°.
same_angle() {
  awk -v a="$1" -v b="$2" -v p="$3" 'BEGIN {
    d = a - b; d -= p * int(d / p); if (d < 0) d += p; if (p - d < d) d = p - d
    exit !(d < 0.05) }'
}
show() { for f; do echo "--- $f"; cat "$f"; done; }
# Whether two candump -L traces (without times) hold the same frames for
# each identifier, in the same order; the differences on stdout.
same_per_sender() {
  same=0
  for id in $(cat "$1" "$2" | cut -d ' ' -f 2 | cut -d '#' -f 1 | sort -u); do
    grep "^[^ ]* $id#" "$1" >per-sender.1 || true
    grep "^[^ ]* $id#" "$2" >per-sender.2 || true
    if ! diff per-sender.1 per-sender.2 >per-sender.d; then
      sed "s/^/$id: /" per-sender.d
      same=1
    fi
  done
  return $same
}
# Whether a trace's commands (0x210) and replies (0x190) are causal by
# sequence number (byte 1, two hex digits): commands numbered 1, 2, 3, ...,
# every reply to a command sent, and the gripper's replies in the order of
# their commands, each command's together; the problems on stdout.
causal() {
  awk '
    { split($2, f, "#"); seq = substr(f[2], 3, 2) }
    f[1] == "210" {
      n++; sent[seq] = 1
      if (seq != sprintf("%02X", n)) { print "command " n " has sequence number " seq; bad = 1 }
    }
    f[1] == "190" && seq != last {
      if (seq in seen) { print "a reply to " seq " after replies to " last; bad = 1 }
      if (last != "" && seq < last) { print "replies to " seq " after replies to " last; bad = 1 }
      seen[seq] = 1; order[++m] = seq; last = seq
    }
    END {
      for (k = 1; k <= m; k++)
        if (!(order[k] in sent)) { print "a reply to " order[k] ", which no command carries"; bad = 1 }
      exit bad
    }' "$1"
}

# gwn gripper-sim in the background (its --json summary in sim.json; it
# ends itself after --idle-secs without a command); back once its heartbeat
# is on the bus.
sim() {
  gwn gripper-sim --can $bus "$task" --json "$@" >sim.json 2>sim.err &
  simpid=$!
  if ! timeout 30 candump -n 1 $bus,710:7FF >/dev/null; then
    echo "vcan: gripper-sim did not start"; cat sim.err
  fi
}
# gwn run with its report in run.json and exit status in $rc (and as the
# function's status, for runs in the background).
run() {
  rc=0
  timeout 60 gwn run --can $bus "$plan" --json "$@" >run.json 2>run.err || rc=$?
  return $rc
}
# watch_command (or watch_reply), then later await_command: back once a
# command frame to the gripper (node 0x10), or a reply from it, was on the
# bus since.
watch_command() {
  timeout 30 candump -n 1 $bus,210:7FF >/dev/null &
  waiter=$!
}
watch_reply() {
  timeout 30 candump -n 1 $bus,190:7FF >/dev/null &
  waiter=$!
}
await_command() { wait $waiter; }
finish_sim() { wait "$simpid" 2>/dev/null || true; }

# 1. The vcan tests of the Rust suite (socketcan in-process).
if timeout 240 vcan-tests --test-threads=1 >tests.log 2>&1; then
  grep '^test result:' tests.log
  ok "cargo vcan tests: $(sed -n 's/^test result: ok\. \([0-9]*\) passed.*/\1/p' tests.log) passed"
else
  bad "cargo vcan tests"; cat tests.log
fi

# 2. The plan from several true orientations, each ending in the grasp its
#    goal promises; the gripper sees the controller go away at the end.
for deg in 5 47 95 133 171; do
  sim --orientation $deg --idle-secs 1.5
  run
  finish_sim
  promised=$(field grasp_deg run.json)
  held=$(field grasp_deg sim.json)
  period=$(field period_deg sim.json)
  if [ $rc -eq 0 ] && [ -n "$promised" ] && [ -n "$held" ] &&
    same_angle "$promised" "$held" "$period" &&
    [ "$(field fault sim.json)" = heartbeat-lost ]; then
    ok "from ${deg}°: goal $(field goal run.json) in $(field steps run.json) steps, held at ${held}° as promised"
  else
    bad "from ${deg}°: exit $rc, promised '$promised', held '$held'"; show run.json run.err sim.json sim.err
  fi
done

# 3. The frames on the wire, as candump shows them, against the example in
#    docs/can-protocol.md byte for byte (heartbeats apart: their number
#    depends on timing, so they are checked on their own). How two senders'
#    frames interleave in a capture is not defined: each identifier's frames
#    are compared in order, and causality by sequence numbers.
candump -L $bus >dump.log &
dumppid=$!
sleep 0.2
sim --orientation 30 --seed 1 --watch-ms 0 --idle-secs 1
run
finish_sim
kill $dumppid
sed -n '/<!-- trace:begin -->/,/<!-- trace:end -->/p' /docs/can-protocol.md | grep "^$bus " >expected.txt
sed 's/^([0-9.]*) //' dump.log | grep -v "^$bus 7[0-9A-F][0-9A-F]#" >wire.txt
if [ $rc -eq 0 ] && [ -s expected.txt ] && same_per_sender expected.txt wire.txt >diff.txt &&
  causal wire.txt >>diff.txt; then
  ok "candump: $(wc -l <wire.txt) frames as docs/can-protocol.md shows them"
else
  bad "candump trace differs from docs/can-protocol.md"; show diff.txt wire.txt run.err
fi
sed 's/^([0-9.]*) //' dump.log >all.txt
if grep -q "^$bus 701#05$" all.txt && grep -q "^$bus 710#05$" all.txt; then
  ok "candump: heartbeats 701#05 (controller) and 710#05 (gripper)"
else
  bad "candump: no heartbeats 701#05 and 710#05"
fi

# 4. A gripper played with cansend: it beats, and answers the first command
#    with the frame given; the run must end in the fault given. (A longer
#    answer time gives the shell time to reply; nobody confirms the safe
#    state, so each case takes three of them.)
by_hand() { # FRAME FAULT WHAT
  (while :; do cansend $bus 710#05; sleep 0.05; done) &
  beat=$!
  watch_command
  run --answer-ms 600 &
  runpid=$!
  await_command && cansend $bus "$1"
  wait $runpid
  kill $beat 2>/dev/null
  wait $beat 2>/dev/null
  got=$(fault_of run.json)
  if [ "$got" = "$2" ]; then ok "$3: $got"; else bad "$3: expected $2, got '$got'"; show run.json run.err; fi
}
by_hand 190#0101 bad-frame "a reply of the wrong length (DLC 2)"
by_hand 190#010901 wrong-sequence "an impostor accepting with sequence number 9"
by_hand 190#020101 wrong-reply "an answer to OPEN for the SQUEEZE"
by_hand 190#01010200 no-contact "a squeeze done without contact"

# 5. Unrelated traffic is ignored: cangen floods the bus with other nodes'
#    replies, heartbeats and emergencies, other identifiers, and extended
#    frames with the gripper's identifiers, all through a plan.
floods=""
for g in "-I 191 -L 4" "-I 711 -L 1" "-I 091 -L 8" "-I 123" "-e -I 190" "-e -I 710 -L 1"; do
  # shellcheck disable=SC2086
  cangen $bus -g 2 $g &
  floods="$floods $!"
done
sim --orientation 77 --idle-secs 1.5
run
finish_sim
# shellcheck disable=SC2086
kill $floods
if [ $rc -eq 0 ] && [ "$(fault_of run.json)" = none ]; then
  ok "a cangen flood of unrelated traffic is ignored"
else
  bad "cangen flood: exit $rc"; show run.json run.err
fi

# 6. The gripper killed mid-plan (once it has accepted the first squeeze:
#    killed before, the request times out), and a fault frame from it: the
#    run stops at once with the documented fault and code 3.
sim --orientation 60 --motion-ms 1500 --idle-secs 5
watch_reply
run &
runpid=$!
await_command
kill -9 $simpid
wait $runpid
rc=$?
finish_sim
if [ $rc -eq 3 ] && [ "$(fault_of run.json)" = heartbeat-lost ] &&
  grep -q '"safe_state": false' run.json; then
  ok "gripper killed mid-plan: heartbeat-lost, safe state unconfirmed"
else
  bad "gripper killed: exit $rc"; show run.json run.err
fi

sim --orientation 60 --motion-ms 1500 --idle-secs 5
watch_command
run &
runpid=$!
await_command
cansend $bus 090#39FF013900000000
wait $runpid
rc=$?
kill $simpid 2>/dev/null
finish_sim
if [ $rc -eq 3 ] && [ "$(fault_of run.json)" = gripper-fault ] &&
  grep -q '"safe_state": true' run.json; then
  ok "an emergency frame (cansend 090#39FF...): gripper-fault, stopped and holding"
else
  bad "emergency frame: exit $rc"; show run.json run.err
fi

# 7. The simulator's own faults.
with_fault() { # SPEC FAULT WHAT [SIM-ARGS]
  spec=$1 want=$2 what=$3
  shift 3
  sim --orientation 20 --fault "$spec" --idle-secs 2 "$@"
  run
  # A run that ends well leaves the gripper to end itself, with its summary.
  [ "$want" = none ] || kill $simpid 2>/dev/null
  finish_sim
  got=$(fault_of run.json)
  if [ "$want" = none ] && [ "$(field squeezes sim.json)" != 2 ]; then
    bad "$what: the gripper squeezed $(field squeezes sim.json) times, not 2"; show sim.json sim.err
  elif [ "$got" = "$want" ]; then ok "$what${got%none}"; else bad "$what: expected $want, got '$got'"; show run.json run.err sim.err; fi
}
with_fault drop=1 none "the first reply lost: retried, not acted on twice, goal reached"
with_fault delay=40 none "every reply 40 ms late: goal reached"
with_fault corrupt=2 bad-frame "a reply one byte short: "
with_fault fault=1 gripper-fault "the gripper faults: "
with_fault no-heartbeat=1 heartbeat-lost "the gripper's heartbeat stops (in a 0.8 s squeeze): " --motion-ms 800
with_fault silent-after=1 heartbeat-lost "the gripper falls silent: "

# 8. Plans the gripper is not for are refused before anything moves.
run --counts-per-mm 500
if [ $rc -eq 3 ] && grep -q '"name": "wrong-calibration"' run.json; then
  ok "a plan for another encoder calibration: wrong-calibration"
else
  bad "calibration: exit $rc"; show run.json run.err
fi
plan=/plans/tray-triangle.gwn run
if [ $rc -eq 3 ] && grep -q '"name": "wrong-domain"' run.json; then
  ok "a tray plan: wrong-domain"
else
  bad "tray plan: exit $rc"; show run.json run.err
fi

# 9. A 10 KiB signed plan over CAN into the controller application's update
#    server (gwn controller): the upload figures of the README.
gwn keygen -o fig.key >/dev/null
gwn plan /plans/figures/chain-10k.toml -o chain.signed --sign fig.key --sequence 1 >/dev/null
timeout 60 gwn controller --can $bus --node 50 --flash fig.flash --key fig.key.pub --updates 1 --for 50 2>ctl.err &
ctl=$!
sleep 0.5
timeout 60 gwn upload chain.signed --can $bus --node 50 --json >up.json 2>up.err
rc=$?
wait $ctl
if [ $rc -eq 0 ] && [ "$(field running up.json)" = "$(field plan_id up.json)" ]; then
  ok "a 10 KiB signed plan over CAN: in force"
  echo "vcan: figure: $(field bytes up.json) bytes, $(field chunks up.json) segments, $(field frames up.json) frames, $(field retries up.json) retries: $(field seconds up.json) s on vcan0, $(field link_seconds up.json) s of frames at 500 kbit/s"
else
  bad "a 10 KiB plan over CAN: exit $rc"; show up.json up.err ctl.err
fi

echo "vcan: suite: $passed passed, $failed failed"
[ $failed -eq 0 ]
