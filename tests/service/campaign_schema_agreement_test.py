#!/usr/bin/python3
"""The campaign schema and the C++ expander accept and reject the same documents.

Feeds tests/service/corpus/{good,bad,semantic}/*.json and campaigns/*.json to both
`pdsfem validate` (the C++ expander) and schemas/campaign.schema.json (Draft 2020-12, with
scene.schema.json resolved locally). good: both accept; bad: both reject; semantic: the schema
accepts and the C++ rejects (rules a schema cannot state: cross-field scene rules, exclusions of
unknown grid keys, the job limit). Also checks that the campaign schema names exactly the dotted
keys the scene schema defines, so that a new scene field cannot be forgotten here.

usage: campaign_schema_agreement_test.py PDSFEM_BINARY SOURCE_DIR
"""
import glob
import json
import os
import subprocess
import sys

import jsonschema


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def validator(source):
    schemas = os.path.join(source, "schemas")
    campaign = load(os.path.join(schemas, "campaign.schema.json"))
    scene = load(os.path.join(schemas, "scene.schema.json"))
    jsonschema.Draft202012Validator.check_schema(campaign)
    # jsonschema 4.10 predates the `referencing` package: a RefResolver with a local store.
    resolver = jsonschema.RefResolver(base_uri="campaign.schema.json", referrer=campaign,
                                      store={"scene.schema.json": scene, "campaign.schema.json": campaign})
    return jsonschema.Draft202012Validator(campaign, resolver=resolver), campaign, scene


def scene_paths(node, prefix=""):
    for key, sub in node.get("properties", {}).items():
        path = prefix + key
        yield path
        yield from scene_paths(sub, path + ".")


def cpp_accepts(binary, path):
    run = subprocess.run([binary, "validate", path], capture_output=True, text=True, timeout=60)
    if run.returncode not in (0, 2):
        raise AssertionError(f"{path}: pdsfem validate exited {run.returncode}: {run.stderr}")
    return run.returncode == 0, (run.stderr or run.stdout).strip()


def main():
    binary, source = sys.argv[1], sys.argv[2]
    check, campaign, scene = validator(source)
    failures = []
    expected_keys = set(scene_paths(scene))
    for name in ("assignment", "grid", "exclusion"):
        keys = set(campaign["$defs"][name]["properties"])
        if keys != expected_keys:
            failures.append(f"$defs/{name} keys differ from the scene schema: "
                            f"missing {sorted(expected_keys - keys)}, extra {sorted(keys - expected_keys)}")
    corpus = os.path.join(source, "tests", "service", "corpus")
    expectations = {"good": (True, True), "bad": (False, False), "semantic": (True, False)}
    cases = [(p, kind) for kind in expectations for p in sorted(glob.glob(os.path.join(corpus, kind, "*.json")))]
    cases += [(p, "good") for p in sorted(glob.glob(os.path.join(source, "campaigns", "*.json")))]
    for path, kind in cases:
        schema_ok = check.is_valid(load(path))
        cpp_ok, message = cpp_accepts(binary, path)
        want_schema, want_cpp = expectations[kind]
        name = os.path.relpath(path, source)
        if schema_ok != want_schema or cpp_ok != want_cpp:
            errors = "; ".join(e.message[:120] for e in check.iter_errors(load(path)))
            failures.append(f"{name} ({kind}): schema {'accepts' if schema_ok else 'rejects'} [{errors}], "
                            f"C++ {'accepts' if cpp_ok else 'rejects'} [{message}]")
        else:
            print(f"ok   {name}: {message.splitlines()[0] if message else ''}")
    for f in failures:
        print("FAIL", f)
    print(f"{len(cases)} documents, {len(failures)} disagreements")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
