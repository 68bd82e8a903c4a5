#!/usr/bin/env python3
"""Where the pickup-finger belt's close pairs come from (issue 7); diagnostic only.

Reads the output of `sowsim_probe_meters readings pickup_finger dem_coarse 50 SEED` (one file per
seed) and, per counted release, lands it on the belt as runner/dem_level.cpp does (v_m t + the
outlet offset along the travel + the closed-form free flight, drop height 0.15 m; no landing
jitter). Each spacing under half the theoretical spacing is put down to
  (a) one clamp dropping two (both releases attributed to the same clamp pass),
  (b) an unheld rider (one of the two attributed to no clamp at its read-out),
  (c) the drop's scatter (two different clamps' tubers),
and the held releases are split by how they left the outlet: x velocity > 0 is a free fall with
the clamp's speed, <= 0 a tuber that struck something after the drop (the seed-box wall).

usage: pickup_belt_breakdown.py OUT_SEED1.txt [OUT_SEED2.txt ...]
"""
import math
import re
import statistics
import sys
from collections import Counter

SPACING_M, PLANTER_M_S, DROP_M, G = 0.20, 6.0 / 3.6, 0.15, 9.81
READING = re.compile(r"reading t (\S+) pocket (\S+) pass (\S+) seeds (\S+) counted (\S+)")
EVENT = re.compile(r"event t (\S+) released body (\S+) pocket (\S+) pass (\S+) counted (\S+) "
                   r"at \((\S+) (\S+) (\S+)\) mm v \((\S+) (\S+) (\S+)\)")


def parse(path):
    readings, events = {}, []
    for line in open(path):
        m = READING.match(line)
        if m:
            readings[(int(m[2]), int(m[3]))] = float(m[1])
            continue
        m = EVENT.match(line)
        if m and int(m[5]):
            events.append(dict(t=float(m[1]), clamp=(int(m[3]), int(m[4])), x=float(m[6]) / 1e3,
                               vx=float(m[9]), vz=float(m[11])))
    return readings, events


def belt_x(e):
    # as fill_output (runner/dem_level.cpp) with analytic::free_flight: u_h = v . travel_dir
    # (travel is -x), beta = atan2(-v_z, -u_h), dx = (v_m - speed cos(beta)) tau = (v_m + u_h) tau
    u_h, down = -e["vx"], -e["vz"]
    tau = (-down + math.sqrt(down * down + 2.0 * G * DROP_M)) / G
    return PLANTER_M_S * e["t"] - e["x"] + (PLANTER_M_S + u_h) * tau


def main(paths):
    causes, kinds, offsets = Counter(), Counter(), {"free": [], "struck": []}
    for path in paths:
        readings, events = parse(path)
        for e in events:
            e["b"] = belt_x(e)
            if e["clamp"][0] >= 0:
                kind = "free" if e["vx"] > 0 else "struck"
                offsets[kind].append(e["b"] - PLANTER_M_S * readings[e["clamp"]])
        events.sort(key=lambda e: e["b"])
        kinds["releases"] += len(events)
        kinds["unheld releases"] += sum(e["clamp"][0] < 0 for e in events)
        for a, b in zip(events, events[1:]):
            kinds["spacings"] += 1
            gap = b["b"] - a["b"]
            if gap > 1.5 * SPACING_M:
                kinds["miss"] += 1
            if gap >= 0.5 * SPACING_M:
                continue
            kinds["multiple"] += 1
            if a["clamp"][0] < 0 or b["clamp"][0] < 0:
                causes["(b) unheld rider"] += 1
            elif a["clamp"] == b["clamp"]:
                causes["(a) one clamp dropped two"] += 1
            else:
                causes["(c) drop scatter, free/struck mixed" if (a["vx"] > 0) != (b["vx"] > 0)
                       else "(c) drop scatter, same kind"] += 1
    print(dict(kinds))
    print(dict(causes))
    for k, v in offsets.items():
        if v:
            print("held, %s: %d, belt offset from its read-out %.1f +- %.1f mm"
                  % (k, len(v), 1e3 * statistics.mean(v), 1e3 * statistics.pstdev(v)))


if __name__ == "__main__":
    main(sys.argv[1:])
