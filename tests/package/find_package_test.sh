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
# The consumer is compiled by the compiler that built the package (a sanitized package's static
# libraries need that compiler's sanitizer runtime).
compiler=(-DCMAKE_CXX_COMPILER="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build_dir/CMakeCache.txt")")
cmake -S "$source_dir/tests/package/consumer" -B "$work/build" "${generator[@]}" "${compiler[@]}" \
  -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >/dev/null
cmake --build "$work/build" >/dev/null
# A sanitized build (TRACKBENCH_SANITIZE) exports its flags with its targets: the consumer's own
# code is compiled with them, without being told (and links, which needs the sanitizer runtimes).
if grep -q '^TRACKBENCH_SANITIZE:BOOL=ON$' "$build_dir/CMakeCache.txt"; then
  for flag in -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer; do
    grep '"command"' "$work/build/compile_commands.json" | grep 'main.cpp' | grep -q -- "$flag" ||
      { echo "the consumer's main.cpp was not compiled with $flag"; exit 1; }
  done
  echo "consumer compiled with the sanitizer flags"
fi
out="$("$work/build/consumer" "$source_dir/scenarios/paper/circle_polar.yaml")"
echo "$out"
# 200 s at 10 ms, and v = r (wl + wr) / 2 = 0.06 * 5 = 0.3 m/s for the URDF's wheels.
[ "$out" = "circle_polar 20000 0.300" ]

# The example controller plugin, built out of tree against the installed package, loaded by the
# installed program: its polar law gives the built-in's trajectory byte for byte.
cmake -S "$source_dir/examples/plugin" -B "$work/plugin" "${generator[@]}" "${compiler[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/plugin" >/dev/null
"$work/prefix/bin/trackbench" run "$source_dir/examples/plugin/circle_plugin_polar.yaml" --quiet --set duration_s=20 \
  --set "plugins=[$work/plugin/polar_plugin.so]" --out "$work/runs/plugin"
"$work/prefix/bin/trackbench" run "$source_dir/scenarios/paper/circle_polar.yaml" --quiet --set duration_s=20 \
  --out "$work/runs/builtin"
cmp "$work/runs/plugin/trajectory.csv" "$work/runs/builtin/trajectory.csv"
echo "out-of-tree plugin: trajectory.csv identical to the built-in polar's ($(wc -l < "$work/runs/plugin/trajectory.csv") lines)"
