#!/usr/bin/env python3
"""What carries the pickup finger's unheld riders (issue 7); diagnostic only.

Reads the output of `sowsim_probe_meters pickup-jam JOB.json SIM_S EVERY $(seq 0 500)` (every
body watched: per frame its disc angle, radius, distance off the disc face, radius, speed, the
splints whose outline it lies within a radius of, in that splint's frame, and the tubers within
2 mm) and, for each counted release no clamp held at its read-out (pocket -1, the belt
breakdown's cause (b)):
  - what it touched in the clearing zone (its own disc angle 30..60 deg, the rollers at the
    default 36/46/56 deg): a splint (under it, behind it, beside its leading / trailing edge,
    beyond an end or corner), a tuber a clamp dropped ("held"), another tuber ("loose"), the
    disc face;
  - the angle at which it left the clamp that carried it up (the last frame at 0..150 deg that
    touches a splint or a held tuber);
  - its way to the drop: through the carrying channel (lying within 5 mm of the channel's
    housing at 150..215 deg), off the guard plate's top (within 5 mm of A's radius at
    100..160 deg), and whether a splint carried it into the drop (splint contact at 150..215).
The touch test for a splint is the distance from the tuber's centre to the splint's 72 x 35 mm
rectangle (corners square) against its radius + 0.5 mm.

usage: pickup_riders.py [--channel-mm 318.65] [--guard-mm 170.3] JAM_SEED1.txt [JAM_SEED2.txt ...]
"""
import math
import re
import sys
from collections import Counter, defaultdict

FRAME = re.compile(r"t (\S+) body (\d+) ang (\S+) r (\S+) ax (\S+) rad (\S+) v (\S+)(.*)")
EVENT = re.compile(r"event t (\S+) released body (\S+) pocket (\S+) pass (\S+) counted (\S+)")
SPLINT = re.compile(r"splint_(\d+) ang \S+ gap \S+ ur (\S+) ut (\S+) face (\S+) tilt \S+")
TUBER = re.compile(r"tuber (\d+) gap (\S+)")
HALF_L, HALF_W = 36.0, 17.5  # the default splint (72 x 35 mm)


def place(ur, ut, face):
    if abs(ur) <= HALF_L and abs(ut) <= HALF_W:
        return "under" if face > 0 else "behind"
    if abs(ur) <= HALF_L:
        return "leading edge" if ut > 0 else "trailing edge"
    end = "outer" if ur > 0 else "inner"
    if abs(ut) <= HALF_W:
        return end + " end"
    return end + (" leading" if ut > 0 else " trailing") + " corner"


def parse(path):
    frames, released, pocket_of = defaultdict(list), [], {}
    for line in open(path):
        m = FRAME.match(line)
        if m:
            rad = float(m[6])
            splints = []
            for _, ur, ut, face in SPLINT.findall(m[8]):
                ur, ut, face = float(ur), float(ut), float(face)
                dx, dy = max(0.0, abs(ur) - HALF_L), max(0.0, abs(ut) - HALF_W)
                if math.sqrt(dx * dx + dy * dy + face * face) < rad + 0.5:
                    splints.append(place(ur, ut, face))
            tubers = [int(b) for b, gap in TUBER.findall(m[8]) if float(gap) < 0.5]
            frames[int(m[2])].append(dict(t=float(m[1]), ang=float(m[3]), r=float(m[4]),
                                          off_disc=float(m[5]) - rad, rad=rad,
                                          splints=splints, tubers=tubers))
            continue
        m = EVENT.match(line)
        if m:
            pocket_of[int(m[2])] = int(m[3])
            if int(m[5]):
                released.append((float(m[1]), int(m[2]), int(m[3])))
    return frames, released, pocket_of


def main(argv):
    channel_mm, guard_mm, paths = 318.65, 170.3, []
    it = iter(argv)
    for a in it:
        if a == "--channel-mm":
            channel_mm = float(next(it))
        elif a == "--guard-mm":
            guard_mm = float(next(it))
        else:
            paths.append(a)
    zone, left_at, route, n = Counter(), Counter(), Counter(), 0
    for path in paths:
        frames, released, pocket_of = parse(path)
        held = lambda b: pocket_of.get(b, -1) >= 0
        for t, body, pocket in released:
            if pocket >= 0:
                continue
            n += 1
            fr = [f for f in frames[body] if t - 1.2 <= f["t"] <= t]
            touched = set()
            for f in fr:
                if 30.0 <= f["ang"] <= 60.0:
                    touched.update("splint " + s for s in f["splints"])
                    touched.update("held tuber" if held(b) else "loose tuber" for b in f["tubers"])
                    if f["off_disc"] < 0.7:
                        touched.add("disc face")
            zone.update(touched)
            up = [f for f in fr if f["ang"] <= 150.0 and (f["splints"] or any(map(held, f["tubers"])))]
            up = [f for f in up if f["ang"] < 200.0]
            leave = up[-1]["ang"] if up else None
            left_at["not carried" if leave is None else "%3d-%3d deg" % (leave // 20 * 20, leave // 20 * 20 + 20)] += 1
            late = [f for f in fr if 150.0 <= f["ang"] <= 215.0]
            top = [f for f in fr if 100.0 <= f["ang"] <= 160.0]
            way = []
            if any(f["r"] + f["rad"] > channel_mm - 5.0 for f in late):
                way.append("channel")
            if any(f["r"] - f["rad"] < guard_mm + 5.0 for f in top):
                way.append("guard top")
            if any(f["splints"] for f in late):
                way.append("splint into the drop")
            route[" + ".join(way) or "free fall"] += 1
            print("%s body %d: clearing zone %s; left at %s; %s" % (
                path.rsplit("/", 1)[-1], body, ", ".join(sorted(touched)) or "-",
                "-" if leave is None else "%.0f deg" % leave, " + ".join(way) or "free fall"))
    print("unheld riders %d" % n)
    print("touched in the clearing zone (30..60 deg):", zone.most_common())
    print("left the clamp that carried it up at:", sorted(left_at.items()))
    print("way to the drop:", route.most_common())


if __name__ == "__main__":
    main(sys.argv[1:])
