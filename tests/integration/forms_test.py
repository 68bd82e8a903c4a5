#!/usr/bin/python3
"""The multipart form reader (api::FormReader) on the checkpoint upload: a part sent twice is
refused naming it (before, the first copy silently won and the upload went on to the lease check),
numbers must be plain decimals (strtod alone read "0x10" as 16 and " 1" as 1), unknown and
missing parts are named; every refusal is a 422 before anything is stored."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402

cases = harness.Cases()


def put(s, fields, files):
    body, ctype = harness.multipart(fields, files)
    return s.request("PUT", "/v1/workers/checkpoint", body, token="worker",
                     headers={"Content-Type": ctype}, validate=False)


def paths(r):
    return [e["path"] for e in r.json()["errors"]]


@cases.case
def checkpoint_form_refusals_name_the_part():
    s = harness.Server(workers=0, lease_seconds=30).start()
    try:
        jid = s.submit(harness.example_document("cell_wheel")).json()["id"]
        good = {"job_id": jid, "lease_token": "none", "worker_id": "w", "simulated_s": "1",
                "replicate": "1", "replicates_finished": "0"}
        blob = [("checkpoint", "c.bin", "application/octet-stream", b"x")]
        # Well formed but not leased: the lease check answers.
        assert put(s, good, blob).status == 409
        r = put(s, good, blob + blob)
        assert r.status == 422 and paths(r) == ["/checkpoint"], (r.status, r.body)
        assert "2 times" in r.json()["errors"][0]["message"], r.body
        for field, text in (("simulated_s", "0x10"), ("simulated_s", "inf"),
                            ("replicate", " 1"), ("replicate", "1.0"),
                            ("replicates_finished", "-1")):
            r = put(s, dict(good, **{field: text}), blob)
            assert r.status == 422 and paths(r) == ["/" + field], (field, text, r.status, r.body)
        r = put(s, dict(good, extra="1"), blob)
        assert r.status == 422 and paths(r) == ["/extra"], (r.status, r.body)
        missing = dict(good)
        del missing["worker_id"]
        r = put(s, missing, [])
        assert r.status == 422 and sorted(paths(r)) == ["/checkpoint", "/worker_id"], r.body
        assert s.get("/v1/jobs/%s/checkpoint" % jid).json()["checkpoint"] is None
    finally:
        s.cleanup()


if __name__ == "__main__":
    sys.exit(cases.run(sys.argv))
