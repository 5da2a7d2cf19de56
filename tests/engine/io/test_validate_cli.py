#!/usr/bin/python3
"""`pdsfem validate` on bad input: the right exit status, the JSON pointer on stderr, never a crash.

Usage: test_validate_cli.py PDSFEM_BINARY PROJECT_SOURCE_DIR

- Every corpus bad/ and parser_only_bad/ document: exit 2, stderr names "error at POINTER" with the
  pointer from expected.json, no crash (a signal shows as a negative return code or >= 128).
- Every good/ document: exit 0.
- Generated hostile files: not JSON, an empty file, binary garbage, a 10 MB array at the root and
  in a field, 100000 nested arrays at the root and in a field, 100000 nested objects, a huge
  string: exit 2 and a pointer, within a time limit. A missing file: exit 1.
"""
import json
import pathlib
import subprocess
import sys
import tempfile

TIME_LIMIT_S = 60


def main():
    binary, root = sys.argv[1], pathlib.Path(sys.argv[2])
    corpus = root / "tests" / "engine" / "io" / "corpus" / "scene"
    expected = json.loads((corpus / "expected.json").read_text())
    problems = []

    def check(path, want_rc, want_pointer=None, label=None):
        label = label or str(path)
        try:
            p = subprocess.run([binary, "validate", str(path)], capture_output=True, timeout=TIME_LIMIT_S)
        except subprocess.TimeoutExpired:
            problems.append(f"{label}: pdsfem validate ran longer than {TIME_LIMIT_S} s")
            return
        err = p.stderr.decode("utf-8", "replace").strip()
        if p.returncode < 0 or p.returncode >= 128:
            problems.append(f"{label}: crashed (return code {p.returncode}): {err[-300:]}")
        elif p.returncode != want_rc:
            problems.append(f"{label}: exit {p.returncode}, expected {want_rc}: {err[-300:]}")
        if want_pointer is not None and f": error at {want_pointer}: " not in err:
            problems.append(f"{label}: stderr does not name the pointer {want_pointer}: {err[-300:]}")
        if want_rc == 2 and len(err) > 2000:
            problems.append(f"{label}: error message of {len(err)} characters (should be one short line)")

    for kind in ("bad", "parser_only_bad"):
        for path in sorted((corpus / kind).glob("*.json")):
            rel = f"{kind}/{path.name}"
            check(path, 2, expected.get(rel, {}).get("pointer", "<missing from expected.json>"), rel)
    for path in sorted((corpus / "good").glob("*.json")):
        check(path, 0, None, f"good/{path.name}")

    deep = 100000
    hostile = {
        "not_json.json": b"this is not JSON\n",
        "empty.json": b"",
        "whitespace.json": b"   \n\t\n",
        "binary.json": bytes(range(256)) * 64,
        "truncated.json": b'{"glass": {"density": 24',
        "big_root_array.json": b"[" + b",".join([b"1.5"] * 2_500_000) + b"]",
        "big_field_array.json": b'{"plate": {"size": [' + b",".join([b"1e-4"] * 1_000_000) + b"]}}",
        "deep_root_arrays.json": b"[" * deep + b"]" * deep,
        "deep_field_arrays.json": b'{"glass": ' + b"[" * deep + b"]" * deep + b"}",
        "deep_objects.json": b'{"a":' * deep + b"1" + b"}" * deep,
        "deep_unclosed.json": b"[" * deep,
        "huge_string.json": b'{"name": "' + b"x" * 5_000_000 + b'"}',
    }
    pointers = {"big_field_array.json": "/plate/size", "deep_field_arrays.json": "/glass",
                "deep_objects.json": "/a", "huge_string.json": "/name"}
    with tempfile.TemporaryDirectory() as tmp:
        for name, data in hostile.items():
            path = pathlib.Path(tmp) / name
            path.write_bytes(data)
            check(path, 2, pointers.get(name, "/"), name)
        check(pathlib.Path(tmp) / "does_not_exist.json", 1, None, "missing file")

    if problems:
        print(f"{len(problems)} problem(s) with pdsfem validate on bad input:")
        for p in problems:
            print("  " + p)
        return 1
    print("pdsfem validate refused every bad input with a pointer and never crashed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
