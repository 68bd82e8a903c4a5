#!/usr/bin/python3
"""Re-run of the cases file's "reference integration" for Chung & Ooi Test 4 (one sphere on a
1000x stiffer plane, Hertz-Mindlin as dem_verification.md section 1, total-force Coulomb cap,
F_n >= 0, tangential damping on, spring reset to -F_t/k_t when sliding, velocity Verlet as
fix nve/sphere, dt = t_c/4000). It reproduces every starred value of the cases file below 32.5 deg
(both materials) to 3-4 digits only with the tangential lever arm c = R; with the engine's default
c = R - delta/2 (LIGGGHTS) the 5 deg spin is ~5 % higher. Why chung_ooi_test.cpp runs that
comparison with TangentialLever::sphere_radius. Usage: /usr/bin/python3 reference_integration_t4.py
"""
import json
import math
import os


def impact(theta_deg, radius, density, youngs, poisson, mu, e, speed, half_overlap_lever, steps_per_tc=4000):
    m = 4.0 / 3.0 * math.pi * radius**3 * density
    inertia = 0.4 * m * radius * radius
    youngs_wall = 1000.0 * youngs
    e_eff = 1.0 / ((1 - poisson**2) / youngs + (1 - poisson**2) / youngs_wall)
    g, g_wall = youngs / (2 * (1 + poisson)), youngs_wall / (2 * (1 + poisson))
    g_eff = 1.0 / ((2 - poisson) / g + (2 - poisson) / g_wall)
    ln_e = math.log(e)
    damp = 2 * math.sqrt(5 / 6) * -ln_e / math.sqrt(ln_e**2 + math.pi**2)
    th = math.radians(theta_deg)
    tc = 2.87 * (m**2 / (radius * e_eff**2 * speed * math.cos(th)))**0.2
    dt = tc / steps_per_tc
    vx, vz, w = speed * math.sin(th), -speed * math.cos(th), 0.0
    z, s = radius - 3 * vz * dt, 0.0

    def forces(z, vx, vz, w, s):
        d = radius - z
        if d <= 0:
            return 0.0, 0.0, 0.0, 0.0, False
        srd = math.sqrt(radius * d)
        kn, sn, st = 4 / 3 * e_eff * srd, 2 * e_eff * srd, 8 * g_eff * srd
        gn, gt = damp * math.sqrt(sn * m), damp * math.sqrt(st * m)
        fn = max(kn * d - gn * vz, 0.0)
        c = radius - 0.5 * d if half_overlap_lever else radius
        vt = vx - w * c
        s += vt * dt
        trial = -st * s - gt * vt
        limit = mu * fn
        if abs(trial) > limit:
            ft = math.copysign(limit, trial)
            s = -ft / st
        else:
            ft = trial
        return ft, fn, -c * ft, s, True

    ft, fn, tq, s, _ = forces(z, vx, vz, w, s)
    touched = False
    while True:
        vx += 0.5 * dt * ft / m; vz += 0.5 * dt * fn / m; w += 0.5 * dt * tq / inertia
        z += dt * vz
        ft, fn, tq, s, touching = forces(z, vx, vz, w, s)
        vx += 0.5 * dt * ft / m; vz += 0.5 * dt * fn / m; w += 0.5 * dt * tq / inertia
        touched |= touching
        if touched and not touching:
            break
    et = vx / (speed * math.sin(th))
    rebound_deg = math.degrees(math.atan2(vx - w * radius, vz))
    return et, abs(w), rebound_deg


def main():
    path = os.path.join(os.path.dirname(__file__), "../../data/dem_verification_cases.json")
    doc = json.load(open(path))
    cases = doc["cases"] if isinstance(doc, dict) else doc
    for c in cases:
        if not c["name"].startswith("chung_ooi_T4"):
            continue
        i = c["inputs"]
        args = (i["radius_m"], i["density"], i["E_Pa"], i["poisson"], i["friction"], i["restitution"], i["speed_m_s"])
        for row in c["expected"]["reference_integration_all_angles"]:
            a = row["incident_deg"]
            if a > 32.5:
                continue
            lever_r = impact(a, *args, half_overlap_lever=False)
            lever_c = impact(a, *args, half_overlap_lever=True)
            print(f"{c['name']} {a:4.0f} deg  file {row['et']:.4f} {row['omega_out_abs']:7.2f} "
                  f"{row['rebound_contact_deg']:6.2f} | c=R {lever_r[0]:.4f} {lever_r[1]:7.2f} {lever_r[2]:6.2f} "
                  f"| c=R-d/2 {lever_c[0]:.4f} {lever_c[1]:7.2f} {lever_c[2]:6.2f}")


if __name__ == "__main__":
    main()
