#!/usr/bin/env python3
"""Side-by-side table of sowsim_bench_dem and LIGGGHTS runs written by run_vs_liggghts.sh.

sowsim logs: <sowsim>/<scene>_t<n>.stdout with lines
  RESULT scene=... threads=... phase=... atoms=... steps=... seconds=... ptps=... key=value ...
LIGGGHTS logs: <liggghts>/<scene>_np<n>.stdout (screen output) and .time (/usr/bin/time -v).
PTPS = atoms x steps / loop time, setup excluded, for both codes.
"""
import argparse
import os
import re
import sys

# Phase 1 is the fall and impact (settle) or the drop and spin-up (drum); phase 2 the settled
# bed, resting (settle) or turning (drum).
PHASE_NAME = {1: "fall", 2: "settled"}
LOOP = re.compile(r"Loop time of ([\d.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
BRK = re.compile(r"^(Pair|Neigh|Comm|Outpt|Other)\s+time \(%\) = ([\d.eE+-]+) \(([\d.eE+-]+)\)")


def max_rss_mib(path):
    try:
        m = re.search(r"Maximum resident set size \(kbytes\): (\d+)", open(path).read())
        return int(m.group(1)) / 1024 if m else None
    except OSError:
        return None


def cpu_seconds(path):
    """User + system CPU seconds of the whole job (/usr/bin/time -v; all ranks for mpirun)."""
    try:
        text = open(path).read()
        u = re.search(r"User time \(seconds\): ([\d.]+)", text)
        s = re.search(r"System time \(seconds\): ([\d.]+)", text)
        return float(u.group(1)) + float(s.group(1)) if u and s else None
    except OSError:
        return None


def liggghts(path):
    """Per phase: steps, atoms, loop s, PTPS, breakdown %, final thermo (ke, rke, zmax, comx, comz)."""
    try:
        lines = open(path + ".stdout").read().splitlines()
    except OSError:
        return []
    phases, last_thermo, cur = [], None, None
    for ln in lines:
        m = LOOP.search(ln)
        if m:
            t, steps, n = float(m.group(1)), int(m.group(3)), int(m.group(4))
            cur = dict(seconds=t, steps=steps, atoms=n, ptps=n * steps / t if t > 0 else float("nan"), brk={})
            if last_thermo and len(last_thermo) >= 7:
                cur.update(ke=last_thermo[2], rke=last_thermo[3], zmax=last_thermo[4],
                           comx=last_thermo[5], comz=last_thermo[6])
            phases.append(cur)
            continue
        m = BRK.match(ln.strip())
        if m and cur is not None:
            cur["brk"][m.group(1)] = float(m.group(3))
            continue
        parts = ln.split()
        if parts and parts[0].isdigit():
            try:
                last_thermo = [float(x) for x in parts]
            except ValueError:
                pass
    return phases


def sowsim(path):
    phases = []
    try:
        lines = open(path + ".stdout").read().splitlines()
    except OSError:
        return phases
    for ln in lines:
        if ln.startswith("RESULT "):
            kv = dict(p.split("=", 1) for p in ln.split()[1:] if "=" in p)
            phases.append(kv)
    return phases


def f(x, fmt="%.3g"):
    try:
        return fmt % float(x)
    except (TypeError, ValueError):
        return "-"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sowsim", required=True)
    ap.add_argument("--liggghts", required=True)
    ap.add_argument("--scenes", required=True)
    ap.add_argument("--cores", required=True)
    ap.add_argument("--require-sowsim", action="store_true",
                    help="exit 1 unless every scene and core count has both sowsim phases with PTPS > 0")
    a = ap.parse_args()
    problems = []
    scenes, cores = a.scenes.split(), a.cores.split()

    print("| scene | cores | phase | steps | LIGGGHTS PTPS | sowsim PTPS | ratio | sowsim split bin/contact/force/integr/walls % "
          "| LIGGGHTS Pair/Neigh/Comm/Other % | zmax mm L / s | com z mm L / s | KE+rot J L / s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    ratio_lines, mem_lines = [], []
    for scene in scenes:
        for n in cores:
            lp = liggghts(os.path.join(a.liggghts, "%s_np%s" % (scene, n)))
            sp = sowsim(os.path.join(a.sowsim, "%s_t%s" % (scene, n)))
            for ph in (1, 2):
                L = lp[ph - 1] if len(lp) >= ph else {}
                S = next((p for p in sp if p.get("phase") == str(ph)), {})
                if a.require_sowsim and not (S and float(S.get("ptps", "0")) > 0):
                    problems.append("no sowsim result for %s cores=%s phase %d" % (scene, n, ph))
                if S and L and int(S.get("steps", -1)) != L.get("steps"):
                    problems.append("step count differs for %s cores=%s phase %d: sowsim %s, LIGGGHTS %s"
                                    % (scene, n, ph, S.get("steps"), L.get("steps")))
                ratio = None
                if L.get("ptps") and S.get("ptps"):
                    ratio = float(S["ptps"]) / L["ptps"]
                split = "-"
                if S:
                    tot = float(S.get("seconds", "nan"))
                    parts = [float(S.get(k, "nan")) / tot * 100 for k in
                             ("binning_s", "contacts_s", "forces_s", "integration_s", "walls_s")]
                    split = "/".join("%.0f" % p for p in parts)
                brk = L.get("brk", {})
                lsplit = "/".join(f(brk.get(k), "%.0f") for k in ("Pair", "Neigh", "Comm", "Other")) if brk else "-"
                ke_l = (L["ke"] + L["rke"]) if "ke" in L else None
                ke_s = (float(S["ke_j"]) + float(S["rke_j"])) if "ke_j" in S else None
                print("| %s | %s | %d | %s | %s | %s | %s | %s | %s | %s / %s | %s / %s | %s / %s |" % (
                    scene, n, ph, S.get("steps", L.get("steps", "-")), f(L.get("ptps")), f(S.get("ptps")),
                    f(ratio, "%.2f"), split, lsplit,
                    f(L["zmax"] * 1e3 if "zmax" in L else None, "%.1f"),
                    f(float(S["zmax_m"]) * 1e3 if "zmax_m" in S else None, "%.1f"),
                    f(L["comz"] * 1e3 if "comz" in L else None, "%.1f"),
                    f(float(S["comz_m"]) * 1e3 if "comz_m" in S else None, "%.1f"),
                    f(ke_l), f(ke_s)))
                if "clump" not in scene:
                    ratio_lines.append("ratio %s_%s cores=%s %s" % (
                        scene, PHASE_NAME[ph], n, f(ratio, "%.3f") if ratio else "n/a"))
            rss_l = max_rss_mib(os.path.join(a.liggghts, "%s_np%s.time" % (scene, n)))
            rss_s = max_rss_mib(os.path.join(a.sowsim, "%s_t%s.time" % (scene, n)))
            rss_self = next((p.get("rss_mib") for p in sp if "rss_mib" in p), None)
            cpu_l = cpu_seconds(os.path.join(a.liggghts, "%s_np%s.time" % (scene, n)))
            cpu_s = cpu_seconds(os.path.join(a.sowsim, "%s_t%s.time" % (scene, n)))
            mem_lines.append("cpu %s cores=%s LIGGGHTS_user_sys_s=%s sowsim_user_sys_s=%s (whole job, both "
                             "phases and set-up)" % (scene, n, f(cpu_l, "%.1f"), f(cpu_s, "%.1f")))
            mem_lines.append("memory %s cores=%s LIGGGHTS_peak_rss_MiB=%s (largest process) sowsim_peak_rss_MiB=%s (getrusage: %s)" % (
                scene, n, f(rss_l, "%.0f"), f(rss_s, "%.0f"), f(rss_self, "%.0f")))
    # Clump scenes: body and sphere PTPS, and the cost of a sphere-step against the sphere scene of
    # the same initial state (settle_clump_5000 -> settle_mono_5000) at the same core count.
    clump_lines = []
    for scene in scenes:
        if "clump" not in scene:
            continue
        base = scene.replace("clump", "mono")
        for n in cores:
            sp = sowsim(os.path.join(a.sowsim, "%s_t%s" % (scene, n)))
            bp = sowsim(os.path.join(a.sowsim, "%s_t%s" % (base, n)))
            for ph in (1, 2):
                S = next((p for p in sp if p.get("phase") == str(ph)), {})
                B = next((p for p in bp if p.get("phase") == str(ph)), {})
                if not S:
                    continue
                cost = "n/a (run %s too)" % base
                if B and float(S.get("sphere_ptps", 0)) > 0:
                    cost = "%.2f" % (float(B["ptps"]) / float(S["sphere_ptps"]))
                clump_lines.append("clump %s_%s cores=%s body_ptps=%s sphere_ptps=%s spheres=%s "
                                   "cost_per_sphere_step_vs_%s=%s" % (
                                       scene, PHASE_NAME[ph], n, f(S.get("ptps")),
                                       f(S.get("sphere_ptps")), S.get("spheres", "-"), base, cost))
    print()
    for ln in clump_lines:
        print(ln)
    for ln in mem_lines:
        print(ln)
    for ln in problems:
        print("PROBLEM " + ln)
    for ln in ratio_lines:
        print(ln)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
