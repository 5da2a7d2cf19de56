#!/usr/bin/python3
"""schemas/scene.schema.json agrees with the C++ parser (`pdsfem validate`) on the scene corpus.

Usage: test_scene_schema.py PDSFEM_BINARY PROJECT_SOURCE_DIR

- The schema is a valid JSON Schema 2020-12 document.
- For every tests/engine/io/corpus/scene/{good,bad}/*.json the schema's verdict (valid / invalid)
  equals `pdsfem validate`'s exit status (0 / 2).
- Every parser_only_bad/*.json (cross-field rules the schema cannot state) is schema-valid, and
  `pdsfem validate` exits 2 on it.
- Every corpus document refused by the parser has an entry in expected.json, and the pointer the
  parser prints on stderr is the expected one.

Documents are read strictly as RFC 8259 JSON: Python's json would accept NaN / Infinity literals,
which nlohmann refuses, so they count as "not JSON" (schema-invalid) here, as in the parser.
Exits non-zero with the list of disagreements.
"""
import json
import pathlib
import subprocess
import sys

import jsonschema


def strict_load(data: bytes):
    def no_constant(name):
        raise ValueError(f"{name} is not JSON")
    return json.loads(data, parse_constant=no_constant)


def schema_verdict(validator, path):
    """(valid, reason) under the schema; text that is not strict JSON is invalid."""
    try:
        doc = strict_load(path.read_bytes())
    except ValueError as e:  # json.JSONDecodeError and UnicodeDecodeError are ValueErrors
        return False, f"not JSON ({e})"
    errors = sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))
    if not errors:
        return True, "valid"
    e = errors[0]
    return False, "/" + "/".join(str(p) for p in e.absolute_path) + ": " + e.message[:100]


def run_validate(binary, path):
    p = subprocess.run([binary, "validate", str(path)], capture_output=True, text=True, timeout=60)
    return p.returncode, p.stderr.strip()


def main():
    if len(sys.argv) != 3:
        print(__doc__)
        return 1
    binary, root = sys.argv[1], pathlib.Path(sys.argv[2])
    schema = json.loads((root / "schemas" / "scene.schema.json").read_text())
    problems = []
    try:
        jsonschema.Draft202012Validator.check_schema(schema)
    except jsonschema.SchemaError as e:
        problems.append(f"schemas/scene.schema.json is not a valid 2020-12 schema: {e.message}")
    if schema.get("$schema") != "https://json-schema.org/draft/2020-12/schema":
        problems.append("schema: $schema is not 2020-12")
    if schema.get("$id") != "scene.schema.json":
        problems.append("schema: $id is not scene.schema.json")
    validator = jsonschema.Draft202012Validator(schema)

    corpus = root / "tests" / "engine" / "io" / "corpus" / "scene"
    expected = json.loads((corpus / "expected.json").read_text())
    counts = {}
    for kind in ("good", "bad", "parser_only_bad"):
        files = sorted((corpus / kind).glob("*.json"))
        counts[kind] = len(files)
        for path in files:
            rel = f"{kind}/{path.name}"
            valid, why = schema_verdict(validator, path)
            rc, stderr = run_validate(binary, path)
            if rc not in (0, 2):
                problems.append(f"{rel}: pdsfem validate exited {rc} (expected 0 or 2): {stderr[-300:]}")
                continue
            if kind == "parser_only_bad":
                if not valid:
                    problems.append(f"{rel}: parser_only_bad must be schema-valid, schema says {why}")
                if rc != 2:
                    problems.append(f"{rel}: parser_only_bad must be refused, pdsfem validate exited {rc}")
            else:
                if valid != (rc == 0):
                    problems.append(f"{rel}: schema says {'valid' if valid else 'invalid: ' + why}, "
                                    f"pdsfem validate exited {rc} {stderr[-300:]}")
                if (kind == "good") != valid:
                    problems.append(f"{rel}: a {kind} document is schema-{'valid' if valid else 'invalid'} ({why})")
            if kind != "good":
                want = expected.get(rel, {}).get("pointer")
                if want is None:
                    problems.append(f"{rel}: no expected pointer in expected.json")
                elif f": error at {want}: " not in stderr:
                    problems.append(f"{rel}: expected the error at {want}, got: {stderr[-300:]}")
    for rel in expected:
        if not rel.startswith("_") and not (corpus / rel).is_file():
            problems.append(f"expected.json names {rel}, which is not in the corpus")
    if counts["good"] < 6 or counts["bad"] < 25 or counts["parser_only_bad"] < 1:
        problems.append(f"corpus too small: {counts}")

    if problems:
        print(f"{len(problems)} disagreement(s) between schemas/scene.schema.json and pdsfem validate:")
        for p in problems:
            print("  " + p)
        return 1
    print(f"schema and parser agree on {sum(counts.values())} documents {counts}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
