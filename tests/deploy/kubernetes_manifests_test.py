#!/usr/bin/python3
"""deploy/kubernetes manifests, parsed (PyYAML) and held to what running sowsim there needs:

- the server is a StatefulSet of exactly one replica (SQLite has one writer) whose data directory
  (--data) is a volumeClaimTemplate mounted into the container, behind a Service that targets the
  port the server listens on (--listen);
- its liveness probe GETs /healthz and its readiness probe /readyz on that port;
- the workers are a Deployment whose --server URL names that Service and port, whose --threads
  equals the container's CPU limit (OpenMP would otherwise start one thread per node core) and
  whose grace period leaves time to hand a job back;
- every container has CPU and memory requests and limits, requests not above limits;
- both read --token-file from the mounted Secret the manifests define, with client= and worker=
  lines; selectors match their pod labels; every option passed is one the executable documents.

`kubectl apply --dry-run=client` resolves each kind through an API server, so it is run only when
a cluster answers (`kubectl version` reaching a server); otherwise the test says it was not run."""

import glob
import os
import shutil
import subprocess
import sys
import urllib.parse

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import deploy_common as common  # noqa: E402

TEST = "kubernetes_manifests"
try:
    import yaml
except ImportError:
    common.skip(TEST, "PyYAML is not installed (Debian package python3-yaml)")

UNITS = {"Ki": 2 ** 10, "Mi": 2 ** 20, "Gi": 2 ** 30, "Ti": 2 ** 40, "k": 1e3, "M": 1e6, "G": 1e9, "m": 1e-3}


def quantity(text):
    """A Kubernetes quantity ("500m", "4", "1Gi") as a number."""
    s = str(text)
    for suffix in sorted(UNITS, key=len, reverse=True):
        if s.endswith(suffix):
            return float(s[: -len(suffix)]) * UNITS[suffix]
    return float(s)


def option(args, name):
    assert name in args, "%s not in %s" % (name, args)
    return args[args.index(name) + 1]


class Checker:
    def __init__(self):
        self.failures = []

    def check(self, ok, what):
        if not ok:
            self.failures.append(what)
        return ok


def load():
    docs = []
    files = sorted(glob.glob(os.path.join(common.DEPLOY_DIR, "kubernetes", "*.yaml")))
    assert files, "no manifests in deploy/kubernetes"
    for path in files:
        with open(path) as f:
            for d in yaml.safe_load_all(f):
                if d:
                    d["_file"] = os.path.basename(path)
                    docs.append(d)
    return files, docs


def one(docs, kind, c):
    found = [d for d in docs if d.get("kind") == kind]
    c.check(len(found) == 1, "expected one %s, found %d" % (kind, len(found)))
    return found[0] if found else None


def check_resources(c, name, container):
    res = container.get("resources", {})
    for part in ("requests", "limits"):
        for key in ("cpu", "memory"):
            c.check(key in res.get(part, {}), "%s: resources.%s.%s missing" % (name, part, key))
    for key in ("cpu", "memory"):
        if key in res.get("requests", {}) and key in res.get("limits", {}):
            c.check(quantity(res["requests"][key]) <= quantity(res["limits"][key]),
                    "%s: %s request %s above its limit %s" % (name, key, res["requests"][key], res["limits"][key]))


def check_selector(c, name, spec):
    sel = spec.get("selector", {}).get("matchLabels", {})
    labels = spec.get("template", {}).get("metadata", {}).get("labels", {})
    c.check(sel and all(labels.get(k) == v for k, v in sel.items()),
            "%s: selector %s does not match the pod labels %s" % (name, sel, labels))


def check_token_mount(c, name, pod, container, secret):
    args = container.get("args", [])
    token_file = option(args, "--token-file")
    mounts = {m["name"]: m for m in container.get("volumeMounts", [])}
    volumes = {v["name"]: v for v in pod.get("volumes", [])}
    hit = [m for m in mounts.values() if token_file.startswith(m["mountPath"].rstrip("/") + "/")]
    if not c.check(len(hit) == 1, "%s: --token-file %s is on no mounted volume" % (name, token_file)):
        return
    vol = volumes.get(hit[0]["name"], {})
    c.check(vol.get("secret", {}).get("secretName") == secret["metadata"]["name"],
            "%s: the token volume is not the Secret %s" % (name, secret["metadata"]["name"]))
    key = os.path.relpath(token_file, hit[0]["mountPath"])
    c.check(key in secret.get("stringData", {}) or key in secret.get("data", {}),
            "%s: the Secret has no key %s for --token-file" % (name, key))


def check_options(c, name, executable, args):
    documented = common.documented_options(executable)
    if documented is None:
        print("note: %s not built, its options in %s not checked against --help" % (executable, name))
        return
    unknown = [o for o in common.options_in(args) if o not in documented]
    c.check(not unknown, "%s: %s does not have %s" % (name, executable, unknown))


def main():
    files, docs = load()
    c = Checker()
    secret = one(docs, "Secret", c)
    service = one(docs, "Service", c)
    sts = one(docs, "StatefulSet", c)
    deploy = one(docs, "Deployment", c)
    if not (secret and service and sts and deploy):
        for f in c.failures:
            print("FAIL %s: %s" % (TEST, f))
        return 1
    tokens = secret.get("stringData", {}).get("tokens", "")
    c.check("client=" in tokens and "worker=" in tokens, "Secret tokens lacks a client= or worker= line")

    # --- server -------------------------------------------------------------------------------
    spec = sts["spec"]
    pod = spec["template"]["spec"]
    server = pod["containers"][0]
    args = server.get("args", [])
    c.check(spec.get("replicas") == 1, "server StatefulSet replicas %s, must be 1 (one SQLite writer)" % spec.get("replicas"))
    c.check(spec.get("serviceName") == service["metadata"]["name"], "StatefulSet serviceName is not the Service")
    check_selector(c, "server", spec)
    c.check(all(service["spec"]["selector"].get(k) == v for k, v in spec["template"]["metadata"]["labels"].items()
                if k in service["spec"]["selector"]) and service["spec"]["selector"],
            "the Service does not select the server pods")
    data_dir = option(args, "--data")
    claims = {t["metadata"]["name"]: t for t in spec.get("volumeClaimTemplates", [])}
    data_mounts = [m for m in server.get("volumeMounts", []) if m["name"] in claims and m["mountPath"].rstrip("/") == data_dir.rstrip("/")]
    c.check(len(data_mounts) == 1, "--data %s is not a volumeClaimTemplate's mount" % data_dir)
    for name, claim in claims.items():
        c.check("storage" in claim["spec"].get("resources", {}).get("requests", {}), "claim %s requests no storage" % name)
    listen_port = int(option(args, "--listen").rsplit(":", 1)[1])
    ports = {p.get("name"): p["containerPort"] for p in server.get("ports", [])}
    c.check(listen_port in ports.values(), "containerPort %s is not the --listen port %d" % (ports, listen_port))
    svc_ports = service["spec"]["ports"]
    target = svc_ports[0].get("targetPort", svc_ports[0]["port"])
    c.check(ports.get(target, target) == listen_port, "Service targetPort %s is not the --listen port %d" % (target, listen_port))
    for probe, path in (("livenessProbe", "/healthz"), ("readinessProbe", "/readyz")):
        get = server.get(probe, {}).get("httpGet", {})
        c.check(get.get("path") == path, "server %s GETs %s, not %s" % (probe, get.get("path"), path))
        port = get.get("port")
        c.check(ports.get(port, port) == listen_port, "server %s port %s is not the --listen port" % (probe, port))
    check_resources(c, "server", server)
    check_token_mount(c, "server", pod, server, secret)
    check_options(c, "server", "sowsim-server", args)

    # --- workers ------------------------------------------------------------------------------
    spec = deploy["spec"]
    pod = spec["template"]["spec"]
    worker = pod["containers"][0]
    args = worker.get("args", [])
    check_selector(c, "worker", spec)
    url = urllib.parse.urlsplit(option(args, "--server"))
    c.check(url.hostname == service["metadata"]["name"], "worker --server host %s is not the Service %s" % (url.hostname, service["metadata"]["name"]))
    c.check(url.port == svc_ports[0]["port"], "worker --server port %s is not the Service port %s" % (url.port, svc_ports[0]["port"]))
    threads = int(option(args, "--threads"))
    cpu_limit = quantity(worker.get("resources", {}).get("limits", {}).get("cpu", 0))
    c.check(threads == cpu_limit, "worker --threads %d differs from its CPU limit %s" % (threads, cpu_limit))
    c.check(pod.get("terminationGracePeriodSeconds", 30) >= 30, "worker grace period under 30 s")
    check_resources(c, "worker", worker)
    check_token_mount(c, "worker", pod, worker, secret)
    check_options(c, "worker", "sowsim-worker", args)

    # --- kubectl ------------------------------------------------------------------------------
    kubectl = shutil.which("kubectl")
    if not kubectl:
        print("kubectl dry-run not run: kubectl is not installed")
    elif subprocess.run([kubectl, "version", "--request-timeout=5s"], capture_output=True, timeout=30).returncode != 0:
        print("kubectl dry-run not run: no API server answers (kubectl needs one to map each kind, even with --dry-run=client)")
    else:
        r = subprocess.run([kubectl, "apply", "--dry-run=client"] + sum((["-f", f] for f in files), []),
                           capture_output=True, text=True, timeout=120)
        print("kubectl apply --dry-run=client: rc %d\n%s" % (r.returncode, (r.stdout + r.stderr).strip()))
        c.check(r.returncode == 0, "kubectl apply --dry-run=client failed")

    for f in c.failures:
        print("FAIL %s: %s" % (TEST, f), flush=True)
    if not c.failures:
        print("PASS %s: %d documents in %d files" % (TEST, len(docs), len(files)), flush=True)
    return 1 if c.failures else 0


if __name__ == "__main__":
    sys.exit(main())
