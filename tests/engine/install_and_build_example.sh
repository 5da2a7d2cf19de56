#!/usr/bin/env bash
# Installs the built engine into a temporary prefix, builds engine/examples/run_scene against it
# with find_package(pdsfem), and runs it on a tiny scene: the library works for a user's project.
set -euo pipefail
build=$1 source=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$source/engine/examples/run_scene" -B "$work/example" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/example" -j2 >/dev/null
cat > "$work/scene.json" <<'JSON'
{"plate": {"size": [40e-6, 30e-6, 30e-6]}, "impactor": {"edge_distance": 15e-6},
 "mesh": {"fine_spacing": 3e-6, "coarse_spacing": 6e-6, "fine_radius": 5e-6},
 "fracture": {"enabled": false}, "time": {"end_time": 5e-9}, "output": {"pictures": false}}
JSON
out=$(LD_LIBRARY_PATH="$work/prefix/lib" "$work/example/run_scene" "$work/scene.json")
echo "$out"
grep -q "peak force" <<<"$out"
