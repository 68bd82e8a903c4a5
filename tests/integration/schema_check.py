"""A small JSON Schema (draft 2020-12 subset) validator and an OpenAPI route matcher.

Debian's python3 has no jsonschema module, so this covers the keywords our schemas and the
server's /v1/openapi.json use: type, properties, required, additionalProperties,
patternProperties, enum, const, minimum/maximum (+ exclusive), minLength/maxLength, pattern,
items/prefixItems, minItems/maxItems, uniqueItems, $ref (local and to schemas/*.schema.json),
allOf/anyOf/oneOf/not, OpenAPI's nullable. Unknown keywords are ignored, as the spec says."""

import json
import os
import re



class SchemaError(AssertionError):
    pass


def _type_ok(value, t):
    if t == "null":
        return value is None
    if t == "boolean":
        return isinstance(value, bool)
    if t == "integer":
        return (isinstance(value, int) and not isinstance(value, bool)) or (
            isinstance(value, float) and value.is_integer())
    if t == "number":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if t == "string":
        return isinstance(value, str)
    if t == "array":
        return isinstance(value, list)
    if t == "object":
        return isinstance(value, dict)
    return True


class Validator:
    def __init__(self, schema_dir):
        self.schema_dir = schema_dir
        self.docs = {}  # file name -> document

    def load(self, name):
        base = name.rsplit("/", 1)[-1]
        if base not in self.docs:
            with open(os.path.join(self.schema_dir, base)) as f:
                self.docs[base] = json.load(f)
        return self.docs[base]

    def resolve(self, ref, root):
        target, _, fragment = ref.partition("#")
        doc = self.load(target) if target else root
        node = doc
        for part in [p for p in fragment.split("/") if p]:
            part = part.replace("~1", "/").replace("~0", "~")
            node = node[int(part)] if isinstance(node, list) else node[part]
        return node, doc

    def errors(self, value, schema, root, path="", out=None):
        out = [] if out is None else out
        if schema is True or schema is None:
            return out
        if schema is False:
            out.append("%s: no value allowed" % (path or "/"))
            return out
        if "$ref" in schema:
            target, doc = self.resolve(schema["$ref"], root)
            self.errors(value, target, doc, path, out)
        if schema.get("nullable") and value is None:
            return out
        t = schema.get("type")
        if t is not None:
            types = t if isinstance(t, list) else [t]
            if not any(_type_ok(value, x) for x in types):
                out.append("%s: expected %s, got %s" % (path or "/", t, type(value).__name__))
                return out
        if "enum" in schema and value not in schema["enum"]:
            out.append("%s: %r not in %r" % (path or "/", value, schema["enum"]))
        if "const" in schema and value != schema["const"]:
            out.append("%s: %r != %r" % (path or "/", value, schema["const"]))
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if "minimum" in schema and value < schema["minimum"]:
                out.append("%s: %r < %r" % (path, value, schema["minimum"]))
            if "maximum" in schema and value > schema["maximum"]:
                out.append("%s: %r > %r" % (path, value, schema["maximum"]))
            if "exclusiveMinimum" in schema and value <= schema["exclusiveMinimum"]:
                out.append("%s: %r <= %r" % (path, value, schema["exclusiveMinimum"]))
            if "exclusiveMaximum" in schema and value >= schema["exclusiveMaximum"]:
                out.append("%s: %r >= %r" % (path, value, schema["exclusiveMaximum"]))
        if isinstance(value, str):
            if "minLength" in schema and len(value) < schema["minLength"]:
                out.append("%s: shorter than %d" % (path, schema["minLength"]))
            if "maxLength" in schema and len(value) > schema["maxLength"]:
                out.append("%s: longer than %d" % (path, schema["maxLength"]))
            if "pattern" in schema and not re.search(schema["pattern"], value):
                out.append("%s: %r does not match %s" % (path, value, schema["pattern"]))
        if isinstance(value, list):
            if "minItems" in schema and len(value) < schema["minItems"]:
                out.append("%s: fewer than %d items" % (path, schema["minItems"]))
            if "maxItems" in schema and len(value) > schema["maxItems"]:
                out.append("%s: more than %d items" % (path, schema["maxItems"]))
            if schema.get("uniqueItems"):
                seen = [json.dumps(v, sort_keys=True) for v in value]
                if len(set(seen)) != len(seen):
                    out.append("%s: items not unique" % path)
            prefix = schema.get("prefixItems", [])
            for i, item in enumerate(value):
                if i < len(prefix):
                    self.errors(item, prefix[i], root, "%s/%d" % (path, i), out)
                elif "items" in schema:
                    self.errors(item, schema["items"], root, "%s/%d" % (path, i), out)
        if isinstance(value, dict):
            props = schema.get("properties", {})
            for name in schema.get("required", []):
                if name not in value:
                    out.append("%s: missing required '%s'" % (path or "/", name))
            patterns = schema.get("patternProperties", {})
            for name, v in value.items():
                child = "%s/%s" % (path, name)
                matched = False
                if name in props:
                    self.errors(v, props[name], root, child, out)
                    matched = True
                for pat, sub in patterns.items():
                    if re.search(pat, name):
                        self.errors(v, sub, root, child, out)
                        matched = True
                if not matched and "additionalProperties" in schema:
                    ap = schema["additionalProperties"]
                    if ap is False:
                        out.append("%s: unknown field '%s'" % (path or "/", name))
                    elif isinstance(ap, dict):
                        self.errors(v, ap, root, child, out)
        for sub in schema.get("allOf", []):
            self.errors(value, sub, root, path, out)
        if "anyOf" in schema:
            if not any(not self.errors(value, s, root, path, []) for s in schema["anyOf"]):
                out.append("%s: matches none of anyOf" % (path or "/"))
        if "oneOf" in schema:
            n = sum(1 for s in schema["oneOf"] if not self.errors(value, s, root, path, []))
            if n != 1:
                out.append("%s: matches %d of oneOf (need 1)" % (path or "/", n))
        if "not" in schema and not self.errors(value, schema["not"], root, path, []):
            out.append("%s: matches 'not'" % (path or "/"))
        return out

    def check(self, value, schema, root, what):
        errs = self.errors(value, schema, root)
        if errs:
            raise SchemaError("%s does not match its schema:\n  %s" % (what, "\n  ".join(errs[:20])))


class OpenApiValidator:
    """Maps a request to its OpenAPI route and validates the answer against that route's schema."""

    def __init__(self, openapi, schema_dir):
        self.openapi = openapi
        self.v = Validator(schema_dir)
        self.routes = []  # (METHOD, template, regex, operation)
        for template, item in openapi.get("paths", {}).items():
            rx = "^" + re.sub(r"\\\{[^/]+?\\\}", "[^/]+", re.escape(template)) + "$"
            for method, op in item.items():
                if method.lower() in ("get", "post", "put", "patch", "delete"):
                    self.routes.append((method.upper(), template, re.compile(rx), op))
        # Literal paths win over templated ones (/v1/jobs/x/trace/data vs /v1/jobs/{id}).
        self.routes.sort(key=lambda r: r[1].count("{"))
        self.unvalidated = set()
        self.undeclared = set()
        self.checked = 0

    def route_table(self):
        return sorted((m, t) for m, t, _, _ in self.routes)

    def match(self, method, path):
        bare = path.split("?", 1)[0]
        for m, template, rx, _ in self.routes:
            if m == method and rx.match(bare):
                return template
        return None

    def _operation(self, method, path):
        bare = path.split("?", 1)[0]
        for m, template, rx, op in self.routes:
            if m == method and rx.match(bare):
                return template, op
        return None, None

    def check(self, method, path, status, content_type, body):
        template, op = self._operation(method, path)
        what = "%s %s -> %d" % (method, path, status)
        if content_type == "application/problem+json" or status >= 400:
            assert content_type == "application/problem+json", "%s: content type %r, not problem+json" % (what, content_type)
            doc = json.loads(body)
            self.v.check(doc, self.v.load("error.schema.json"), self.v.load("error.schema.json"), what)
            assert doc["status"] == status, "%s: problem status %s" % (what, doc["status"])
            self.checked += 1
            return
        if op is None:
            return  # not an API route (dashboard files)
        responses = op.get("responses", {})
        resp = responses.get(str(status)) or responses.get("%dXX" % (status // 100))
        if resp is None:
            # A 2xx the route table does not declare (e.g. the 200 of an idempotent replay).
            self.undeclared.add((method, template, status))
            resp = responses.get("default", {})
        if "$ref" in resp:
            resp, _ = self.v.resolve(resp["$ref"], self.openapi)
        content = resp.get("content", {})
        media = content.get(content_type)
        if content_type != "application/json":
            return
        if media is not None and "schema" in media:
            self.v.check(json.loads(body), media["schema"], self.openapi, what)
            self.checked += 1
            return
        # A JSON answer whose route names no schema: every-route tests fail on these.
        self.unvalidated.add((method, template, status))
