#!/usr/bin/python3
"""Runs a benchmark command only while the (shared) machine is otherwise idle.

    quiet_run.py [--exclude-pid PID ...] [--max-foreign 0.05] [--attempts 8]
                 [--wait 600] [--note FILE] -- COMMAND [ARGS ...]

The CPU time of every process that is not ours (not this script, not the
command, not an --exclude-pid such as the server under test) is read from
/proc/*/stat every 0.2 s. The command starts once foreign processes used less
than --max-foreign cores for 2 s running; if they used more than that, on
average, while it ran, it is run again (at most --attempts times, keeping the
last). The foreign load of the kept attempt goes to stderr and to --note.
Every wait is bounded (--wait seconds in all before giving up and running
anyway, noted as such).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from typing import Dict, Set

TICK = os.sysconf("SC_CLK_TCK")


def cpu_ticks() -> Dict[int, int]:
    ticks: Dict[int, int] = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat", "rb") as file:
                text = file.read().decode(errors="replace")
        except OSError:
            continue
        # The command name is in parentheses and may hold spaces.
        fields = text[text.rfind(")") + 2:].split()
        ticks[int(entry)] = int(fields[11]) + int(fields[12])  # utime + stime
    return ticks


class ForeignMeter:
    """Foreign CPU time between samples; processes first seen count whole."""

    def __init__(self, ours: Set[int]):
        self.ours = ours
        self.last = cpu_ticks()

    def sample(self) -> int:
        now = cpu_ticks()
        used = 0
        for pid, ticks in now.items():
            if pid in self.ours:
                continue
            used += ticks - self.last.get(pid, 0)
        self.last = now
        return max(used, 0)


def foreign_cores(meter: ForeignMeter, seconds: float) -> float:
    begin = time.monotonic()
    used = 0
    while time.monotonic() - begin < seconds:
        time.sleep(0.2)
        used += meter.sample()
    return used / TICK / (time.monotonic() - begin)


def main(argv) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--exclude-pid", type=int, action="append", default=[])
    parser.add_argument("--max-foreign", type=float, default=0.05)
    parser.add_argument("--attempts", type=int, default=8)
    parser.add_argument("--wait", type=float, default=600.0)
    parser.add_argument("--note", default="")
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command")
    ours = {os.getpid(), os.getppid(), *args.exclude_pid}
    give_up = time.monotonic() + args.wait
    code, foreign, attempt, waited_out = 1, 0.0, 0, False
    for attempt in range(1, args.attempts + 1):
        meter = ForeignMeter(ours)
        # Two quiet seconds in a row before starting.
        while foreign_cores(meter, 2.0) > args.max_foreign:
            if time.monotonic() > give_up:
                waited_out = True
                break
        meter = ForeignMeter(ours)
        begin = time.monotonic()
        used = 0
        process = subprocess.Popen(command)
        ours.add(process.pid)
        meter.ours = ours
        while process.poll() is None:
            time.sleep(0.2)
            used += meter.sample()
        used += meter.sample()
        code = process.returncode
        ours.discard(process.pid)
        foreign = used / TICK / max(time.monotonic() - begin, 1e-3)
        print(f"quiet_run: attempt {attempt}: foreign load {foreign:.3f} cores", file=sys.stderr)
        if foreign <= args.max_foreign or waited_out or time.monotonic() > give_up:
            break
    note = (f"foreign_load={foreign:.3f} attempts={attempt}"
            + (" (gave up waiting for quiet)" if foreign > args.max_foreign else ""))
    if args.note:
        with open(args.note, "w", encoding="utf-8") as file:
            file.write(note + "\n")
    print(f"quiet_run: {note}", file=sys.stderr)
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
