#!/usr/bin/python3
"""A SIGTERM in the first milliseconds of sowsim-server must end it (issue 9, Service::stop
before listen): real processes, each sent SIGTERM early in its start-up. Even starts get it the
moment the server prints "listening on" (bound, signal thread about to start, accept loop not
yet running: the window of the race); odd ones at a delay after exec spread over the whole
start-up (token file, store open and migrations, bind).

httplib's Server::stop() does nothing until its accept loop has started, so a stop that came
first was lost and the process then waited in accept for good. Every start here must exit within
EXIT_BOUND_S, with status 0 (stopped cleanly) or -SIGTERM (the signal came before the server
blocked it: the default action, also an exit). Afterwards the data directory opens again: a
server started on it answers /healthz. Environment: SIGTERM_STARTS (default 40)."""

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "integration"))
import harness  # noqa: E402

STARTS = int(os.environ.get("SIGTERM_STARTS", "40"))
EXIT_BOUND_S = 10.0


def wait_healthz(url, timeout_s):
    deadline = time.time() + timeout_s
    while time.time() < deadline:
        try:
            with urllib.request.urlopen(url + "/healthz", timeout=1) as r:
                if r.status == 200:
                    return True
        except OSError:
            time.sleep(0.05)
    return False


def main():
    exe = os.path.join(harness.BIN_DIR, "sowsim-server")
    work = tempfile.mkdtemp(prefix="sowsim-sigterm-")
    data = os.path.join(work, "data")
    hung, by_status, took = 0, {}, []
    startup_s = 0.0
    try:
        # The first start creates the store and its tokens; later ones open the existing store,
        # the common case of a restart.
        for i in range(STARTS):
            port = harness.free_port()
            log = open(os.path.join(work, "server-%d.log" % i), "wb")
            proc = subprocess.Popen(
                [exe, "--listen", "127.0.0.1:%d" % port, "--data", data, "--workers", "0",
                 "--token-file", os.path.join(data, "tokens")],
                stdout=subprocess.PIPE, stderr=log)
            started = time.time()
            if i % 2 == 0:
                line = proc.stdout.readline()
                if i == 0:
                    startup_s = time.time() - started
                if not line.startswith(b"listening on"):
                    print("FAIL start %d printed %r instead of its address" % (i, line))
                    return 1
            else:
                # Over 1.2 times the first start's time to "listening": before, during and
                # after the store opens and the port binds.
                time.sleep(1.2 * startup_s * (i // 2) / max(STARTS // 2, 1))
            sent = time.time()
            proc.send_signal(signal.SIGTERM)
            try:
                rc = proc.wait(timeout=EXIT_BOUND_S)
                took.append(time.time() - sent)
                by_status[rc] = by_status.get(rc, 0) + 1
            except subprocess.TimeoutExpired:
                hung += 1
                proc.kill()
                proc.wait()
                by_status["hung"] = by_status.get("hung", 0) + 1
            log.close()
            proc.stdout.close()
        bad = {k: v for k, v in by_status.items() if k not in (0, -signal.SIGTERM)}
        print("  %d starts (start-up to 'listening' %.3f s), SIGTERM at 'listening' or 0-%.0f ms "
              "after exec: exit statuses %s; slowest exit %.3f s"
              % (STARTS, startup_s, 1200 * startup_s, by_status,
                 max(took) if took else float("nan")))
        if hung or bad:
            print("FAIL %d of %d starts did not exit within %.0f s of SIGTERM (statuses %s)"
                  % (hung, STARTS, EXIT_BOUND_S, by_status))
            return 1
        # The store the interrupted starts left opens: a server on it serves.
        port = harness.free_port()
        proc = subprocess.Popen(
            [exe, "--listen", "127.0.0.1:%d" % port, "--data", data, "--workers", "0",
             "--token-file", os.path.join(data, "tokens")],
            stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT)
        try:
            if not wait_healthz("http://127.0.0.1:%d" % port, 20):
                print("FAIL a server on the data directory the interrupted starts left does not "
                      "answer /healthz")
                return 1
        finally:
            proc.send_signal(signal.SIGTERM)
            proc.wait(timeout=EXIT_BOUND_S)
        print("  the data directory opens again afterwards (/healthz 200)")
        print("PASS")
        return 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
