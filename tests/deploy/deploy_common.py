"""What the deploy tests share: where the repository and the build are, the skip convention, and
the options each executable documents in its --help (a deploy file that passes an option the
binary does not have fails at start, so the tests hold every option to that list)."""

import os
import re
import subprocess
import sys

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD_DIR = os.path.abspath(os.environ.get("BUILD_DIR", os.path.join(SOURCE_DIR, "build")))
BIN_DIR = os.path.join(BUILD_DIR, "bin")
# SOWSIM_DEPLOY_DIR: check another copy of deploy/ (how the tests themselves were shown to fail)
DEPLOY_DIR = os.environ.get("SOWSIM_DEPLOY_DIR", os.path.join(SOURCE_DIR, "deploy"))
SKIP = 77  # CTest SKIP_RETURN_CODE


def skip(test, why):
    print("SKIP %s: %s" % (test, why), flush=True)
    sys.exit(SKIP)


def documented_options(executable):
    """The --long-options an executable's --help lists, or None when it is not built."""
    exe = os.path.join(BIN_DIR, executable)
    if not os.access(exe, os.X_OK):
        return None
    r = subprocess.run([exe, "--help"], capture_output=True, text=True, timeout=30)
    return set(re.findall(r"--[a-z][a-z0-9-]*", r.stdout + r.stderr))


def options_in(args):
    """The --options in an argument list (values and positional words left out)."""
    return [a.split("=", 1)[0] for a in args if a.startswith("--")]
