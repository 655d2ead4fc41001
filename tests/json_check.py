"""json_check.py SCHEMA DEF FILE...: validate each FILE (one JSON document)
against the definition $defs/DEF of SCHEMA (JSON Schema 2020-12), by the
jsonschema package (Debian python3-jsonschema).  Exit 0 when all are
valid; else each error on stderr, with its place in the document, and 1."""
import json
import sys

import jsonschema


def main():
    schema_path, name, files = sys.argv[1], sys.argv[2], sys.argv[3:]
    with open(schema_path) as f:
        schema = json.load(f)
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    sub = dict(schema)
    sub["$ref"] = "#/$defs/" + name
    if name not in schema["$defs"]:
        print("no definition %s in %s" % (name, schema_path), file=sys.stderr)
        return 1
    validator = cls(sub)
    bad = 0
    for path in files:
        with open(path) as f:
            doc = json.load(f)
        for e in validator.iter_errors(doc):
            where = "/".join(str(p) for p in e.absolute_path)
            print("%s: %s at /%s: %s" % (path, name, where, e.message),
                  file=sys.stderr)
            bad = 1
    return bad


if __name__ == "__main__":
    sys.exit(main())
