#!/usr/bin/python3
"""deploy/systemd units pass `systemd-analyze verify`, and every option their ExecStart passes is one
the executable documents.

systemd-analyze verify loads each unit as systemd would (sections, keys and values parsed, the
dependencies it names resolved against this machine's units, ExecStart's program executable); it
prints a complaint for an unknown key or an unparsable value yet still exits 0, so any line it
prints fails the test too. The units name /opt/sowsim/bin/, where an installation puts the
binaries; the test verifies copies that name this build's bin/ instead (the only change). The
template sowsim-worker@.service is verified through an instance, sowsim-worker@1.service. A
broken copy (an unknown key) must be reported, which shows this systemd version's verify catches
what the test relies on. Without systemd-analyze the test exits 77 (CTest: skipped) saying so."""

import glob
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as common  # noqa: E402

TEST = "systemd_units"
INSTALL_BIN = "/opt/sowsim/bin/"


def exec_start_args(text):
    """ExecStart's words, with the unit's backslash-continued lines joined."""
    joined = text.replace("\\\n", " ")
    for line in joined.splitlines():
        if line.startswith("ExecStart="):
            return line[len("ExecStart="):].split()
    raise AssertionError("no ExecStart= line")


def verify(paths, cwd):
    r = subprocess.run(["systemd-analyze", "verify"] + paths, cwd=cwd, capture_output=True,
                       text=True, timeout=60)
    return r.returncode, (r.stdout + r.stderr).strip()


def main():
    tool = shutil.which("systemd-analyze")
    if not tool:
        common.skip(TEST, "systemd-analyze is not installed (Debian package systemd); the units were not verified")
    units = sorted(glob.glob(os.path.join(common.DEPLOY_DIR, "systemd", "*.service")))
    assert units, "no units in deploy/systemd"
    missing = [b for b in ("sowsim-server", "sowsim-worker") if not os.access(os.path.join(common.BIN_DIR, b), os.X_OK)]
    if missing:
        common.skip(TEST, "%s not built in %s (verify checks ExecStart's program exists)" % (", ".join(missing), common.BIN_DIR))

    work = tempfile.mkdtemp(prefix="sowsim-units-")
    failures = []
    try:
        names = []
        for path in units:
            with open(path) as f:
                text = f.read()
            args = exec_start_args(text)
            if not args[0].startswith(INSTALL_BIN):
                failures.append("%s: ExecStart runs %s, not a binary under %s" % (os.path.basename(path), args[0], INSTALL_BIN))
                continue
            exe = os.path.basename(args[0])
            documented = common.documented_options(exe)
            unknown = [o for o in common.options_in(args[1:]) if o not in documented]
            if unknown:
                failures.append("%s: %s does not have %s" % (os.path.basename(path), exe, ", ".join(unknown)))
            copy = text.replace(INSTALL_BIN, common.BIN_DIR.rstrip("/") + "/")
            name = os.path.basename(path)
            with open(os.path.join(work, name), "w") as f:
                f.write(copy)
            names.append(name.replace("@.service", "@1.service"))

        rc, out = verify(["./" + n for n in names], work)
        print("systemd-analyze verify %s -> rc %d%s" % (" ".join(names), rc, (":\n" + out) if out else ", no complaint"), flush=True)
        if rc != 0 or out:
            failures.append("systemd-analyze verify: rc %d: %s" % (rc, out))

        # The checker itself: a copy with an unknown key must be reported.
        with open(os.path.join(work, names[0].replace("@1", "@"))) as f:
            text = f.read()
        with open(os.path.join(work, "broken.service"), "w") as f:
            f.write(text.replace("[Service]\n", "[Service]\nRestartSecs=2\n", 1))
        rc, out = verify(["./broken.service"], work)
        if "RestartSecs" not in out:
            failures.append("systemd-analyze verify did not report an unknown key (rc %d, output %r):"
                            " this check would pass anything" % (rc, out))
    finally:
        shutil.rmtree(work, ignore_errors=True)

    for f in failures:
        print("FAIL %s: %s" % (TEST, f), flush=True)
    if not failures:
        print("PASS %s: %d unit(s) verified" % (TEST, len(units)), flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
