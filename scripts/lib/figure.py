#!/usr/bin/env python3
"""Writes one figure record for scripts/figures:

    figure.py OUT GROUP NAME KIND TASKS COMMAND < OUTPUT

OUTPUT is what COMMAND printed; KIND says how to read it: `json` (a gwn
--json report or a benchmark's JSON), `per-step` (scripts/bench-executor or
scripts/firmware-bench lines "PLAN: N ... per step (S steps)"), `sizes`
(KEY VALUE lines), `fuzz` (scripts/fuzz's summary lines), `seconds` (one
number per line). TASKS is a space-separated list of the task files used.
The record: {group, name, command, tasks, date, result}."""
import datetime
import json
import re
import sys


def per_step(text):
    rows = {}
    for line in text.splitlines():
        m = re.match(r"^(\S+): (\d+) .*per step \((\d+) steps\)", line)
        if m:
            rows[m.group(1)] = {"instructions": int(m.group(2)), "steps": int(m.group(3))}
    return rows


def sizes(text):
    rows = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 2 and re.fullmatch(r"-?\d+", parts[-1]):
            rows[" ".join(parts[:-1])] = int(parts[-1])
    return rows


def fuzz(text):
    rows = {}
    for line in text.splitlines():
        m = re.match(r"^fuzz: (\w+): clean, (\d+) runs in (\d+) s", line)
        if m:
            rows[m.group(1)] = {"runs": int(m.group(2)), "seconds": int(m.group(3))}
        elif re.match(r"^fuzz: \w+: FAILED", line):
            sys.exit("figure.py: a fuzz target failed: " + line)
    return rows


def main():
    out, group, name, kind, tasks, command = sys.argv[1:7]
    text = sys.stdin.read()
    readers = {
        "json": json.loads,
        "per-step": per_step,
        "sizes": sizes,
        "fuzz": fuzz,
        "seconds": lambda t: [float(x) for x in t.split()],
    }
    result = readers[kind](text)
    if not result:
        sys.exit(f"figure.py: {group}/{name}: nothing to record from {command!r}")
    record = {
        "group": group,
        "name": name,
        "command": command,
        "tasks": tasks.split(),
        "date": datetime.date.today().isoformat(),
        "result": result,
    }
    with open(out, "w") as f:
        json.dump(record, f, indent=1, sort_keys=True)
        f.write("\n")


main()
