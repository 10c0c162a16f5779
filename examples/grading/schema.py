"""A small JSON Schema (draft 2020-12) validator, standard library only, for the keywords the
grading schemas use. It refuses a schema that uses any other keyword, so it cannot silently
accept what a full validator would refuse; tests/grade/ holds it to python3-jsonschema on the
assignment schema and many good and bad documents.

    errors = validate(instance, schema)   # [(json_pointer, reason), ...], [] when valid
"""

import math
import re

# Keywords that only annotate.
_ANNOTATIONS = {"$schema", "$id", "$comment", "title", "description", "default", "examples",
                "contentEncoding", "contentMediaType", "x-message", "deprecated"}
_ASSERTIONS = {"type", "enum", "const", "properties", "required", "additionalProperties",
               "propertyNames", "minProperties", "maxProperties", "items", "minItems",
               "maxItems", "uniqueItems", "minimum", "maximum", "exclusiveMinimum",
               "exclusiveMaximum", "minLength", "maxLength", "pattern", "anyOf", "oneOf",
               "allOf", "not", "$ref", "$defs"}


class SchemaError(Exception):
    """The schema itself uses something this validator does not implement."""


def pointer_token(token):
    return str(token).replace("~", "~0").replace("/", "~1")


def _is_type(value, name):
    if name == "object":
        return isinstance(value, dict)
    if name == "array":
        return isinstance(value, list)
    if name == "string":
        return isinstance(value, str)
    if name == "boolean":
        return isinstance(value, bool)
    if name == "null":
        return value is None
    if isinstance(value, bool):
        return False
    if name == "number":
        return isinstance(value, (int, float)) and not (isinstance(value, float)
                                                        and not math.isfinite(value))
    if name == "integer":
        return isinstance(value, int) or (isinstance(value, float) and value.is_integer())
    raise SchemaError(f"unknown type {name!r}")


def _type_name(value):
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"


def _equal(a, b):
    """JSON equality: 1 == 1.0, but true != 1."""
    if isinstance(a, bool) or isinstance(b, bool):
        return isinstance(a, bool) and isinstance(b, bool) and a == b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return a == b
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_equal(x, y) for x, y in zip(a, b))
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_equal(a[k], b[k]) for k in a)
    return type(a) is type(b) and a == b


def _show(value, limit=60):
    import json
    text = json.dumps(value, ensure_ascii=False)
    return text if len(text) <= limit else text[:limit - 3] + "..."


class Validator:
    def __init__(self, schema):
        self.root = schema
        self._check_schema(schema, "#")

    def _check_schema(self, schema, where):
        if isinstance(schema, bool):
            return
        if not isinstance(schema, dict):
            raise SchemaError(f"{where}: a schema must be an object or a boolean")
        for key, value in schema.items():
            if key in _ANNOTATIONS:
                continue
            if key not in _ASSERTIONS:
                raise SchemaError(f"{where}: keyword {key!r} is not implemented")
            if key in ("properties", "$defs"):
                for name, sub in value.items():
                    self._check_schema(sub, f"{where}/{key}/{name}")
            elif key in ("additionalProperties", "items", "not", "propertyNames"):
                self._check_schema(value, f"{where}/{key}")
            elif key in ("anyOf", "oneOf", "allOf"):
                for i, sub in enumerate(value):
                    self._check_schema(sub, f"{where}/{key}/{i}")
            elif key == "$ref" and not str(value).startswith("#/"):
                raise SchemaError(f"{where}: only local references are implemented")

    def _resolve(self, ref):
        node = self.root
        for token in ref[2:].split("/"):
            node = node[token.replace("~1", "/").replace("~0", "~")]
        return node

    def errors(self, instance):
        out = []
        self._validate(instance, self.root, "", out)
        return out

    def _validate(self, value, schema, path, out):
        if schema is True:
            return
        if schema is False:
            out.append((path, "is not allowed here"))
            return
        if "$ref" in schema:
            self._validate(value, self._resolve(schema["$ref"]), path, out)
        if "type" in schema:
            names = schema["type"] if isinstance(schema["type"], list) else [schema["type"]]
            if not any(_is_type(value, n) for n in names):
                out.append((path, f"must be {' or '.join(_article(n) for n in names)}, "
                                  f"got {_type_name(value)} ({_show(value)})"))
                return
        if "enum" in schema and not any(_equal(value, e) for e in schema["enum"]):
            out.append((path, f"must be one of {', '.join(_show(e) for e in schema['enum'])}; "
                              f"got {_show(value)}"))
        if "const" in schema and not _equal(value, schema["const"]):
            out.append((path, f"must be {_show(schema['const'])}"))
        if isinstance(value, dict):
            self._object(value, schema, path, out)
        if isinstance(value, list):
            self._array(value, schema, path, out)
        if isinstance(value, str):
            length = len(value)
            if "minLength" in schema and length < schema["minLength"]:
                out.append((path, "must not be empty" if schema["minLength"] == 1 else
                            f"must be at least {schema['minLength']} characters long"))
            if "maxLength" in schema and length > schema["maxLength"]:
                out.append((path, f"must be at most {schema['maxLength']} characters long "
                                  f"(it has {length})"))
            if "pattern" in schema and not re.search(schema["pattern"], value):
                out.append((path, f"{_show(value)} does not match the pattern "
                                  f"{schema['pattern']}"))
        if _is_type(value, "number"):
            if "minimum" in schema and value < schema["minimum"]:
                out.append((path, f"must be at least {_show(schema['minimum'])}, got {_show(value)}"))
            if "maximum" in schema and value > schema["maximum"]:
                out.append((path, f"must be at most {_show(schema['maximum'])}, got {_show(value)}"))
            if "exclusiveMinimum" in schema and value <= schema["exclusiveMinimum"]:
                out.append((path, f"must be more than {_show(schema['exclusiveMinimum'])}, "
                                  f"got {_show(value)}"))
            if "exclusiveMaximum" in schema and value >= schema["exclusiveMaximum"]:
                out.append((path, f"must be less than {_show(schema['exclusiveMaximum'])}, "
                                  f"got {_show(value)}"))
        for sub in schema.get("allOf", []):
            self._validate(value, sub, path, out)
        if "anyOf" in schema:
            if not any(not self._sub_errors(value, sub, path) for sub in schema["anyOf"]):
                out.append((path, schema.get("x-message", "matches none of the allowed forms")))
        if "oneOf" in schema:
            matched = sum(1 for sub in schema["oneOf"] if not self._sub_errors(value, sub, path))
            if matched != 1:
                out.append((path, schema.get("x-message", "must match exactly one of the "
                                                          "allowed forms")))
        if "not" in schema and not self._sub_errors(value, schema["not"], path):
            out.append((path, schema.get("x-message", "has a form that is not allowed")))

    def _sub_errors(self, value, schema, path):
        out = []
        self._validate(value, schema, path, out)
        return out

    def _object(self, value, schema, path, out):
        for name in schema.get("required", []):
            if name not in value:
                out.append((f"{path}/{pointer_token(name)}", "is required"))
        properties = schema.get("properties", {})
        extra = schema.get("additionalProperties", True)
        for name, item in value.items():
            where = f"{path}/{pointer_token(name)}"
            if "propertyNames" in schema:
                for _, reason in self._sub_errors(name, schema["propertyNames"], where):
                    out.append((where, f"the key {reason}"))
            if name in properties:
                self._validate(item, properties[name], where, out)
            elif extra is False:
                allowed = ", ".join(properties) if properties else "none"
                out.append((where, f"is not a known key (allowed here: {allowed})"))
            elif isinstance(extra, dict):
                self._validate(item, extra, where, out)
        if "minProperties" in schema and len(value) < schema["minProperties"]:
            out.append((path, "must not be empty" if schema["minProperties"] == 1 else
                        f"must have at least {schema['minProperties']} keys"))
        if "maxProperties" in schema and len(value) > schema["maxProperties"]:
            out.append((path, f"must have at most {schema['maxProperties']} keys"))

    def _array(self, value, schema, path, out):
        if "minItems" in schema and len(value) < schema["minItems"]:
            out.append((path, "must not be empty" if schema["minItems"] == 1 else
                        f"must have at least {schema['minItems']} items"))
        if "maxItems" in schema and len(value) > schema["maxItems"]:
            out.append((path, f"must have at most {schema['maxItems']} items "
                              f"(it has {len(value)})"))
        if schema.get("uniqueItems"):
            for i in range(len(value)):
                if any(_equal(value[i], value[j]) for j in range(i)):
                    out.append((f"{path}/{i}", f"repeats {_show(value[i])}"))
        if "items" in schema:
            for i, item in enumerate(value):
                self._validate(item, schema["items"], f"{path}/{i}", out)


def _article(name):
    return {"object": "an object", "array": "an array", "integer": "an integer",
            "null": "null"}.get(name, f"a {name}")


def validate(instance, schema):
    """The errors of `instance` against `schema` as (JSON pointer, reason) pairs."""
    return Validator(schema).errors(instance)
