#!/usr/bin/env bash
# Installs the build into a temporary prefix, builds a separate project against it with
# find_package(trackbench), and runs it: the exported targets and their dependencies are usable.
set -euo pipefail
build_dir="$1" source_dir="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$source_dir/tests/package/consumer" -B "$work/build" "${generator[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
out="$("$work/build/consumer" "$source_dir/scenarios/paper/circle_polar.yaml")"
echo "$out"
# 200 s at 10 ms, and v = r (wl + wr) / 2 = 0.06 * 5 = 0.3 m/s for the URDF's wheels.
[ "$out" = "circle_polar 20000 0.300" ]
