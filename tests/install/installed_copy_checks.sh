#!/usr/bin/env bash
# Run by installed_copy_test.sh inside a mount namespace where the source and build trees are
# empty tmpfs mounts: every command of the README and docs, from the installed copy at PREFIX (a
# moved one), with the assertions on their outputs.
#   installed_copy_checks.sh PREFIX PYTHON_DIR WORK SANITIZED HIDDEN_BUILD HIDDEN_SOURCE
set -euo pipefail
prefix="$1" python_dir="$2" work="$3" sanitized="$4" hidden_build="$5" hidden_source="$6" compiler="$7"
data="$prefix/share/trackbench"
tb="$prefix/bin/trackbench"
out="$work/out"
fail() { echo "installed_copy_checks: FAIL: $*" >&2; exit 1; }
step() { echo "--- $*"; }
# has FILE TEXT: FILE holds TEXT (fixed string).
has() { grep -qF -- "$2" "$1" || fail "$1 does not contain '$2'"; }
# names_urdf FILE PATH: the resolved scenario FILE names the URDF PATH (YAML may quote it).
names_urdf() { grep -qxE -- " *urdf: \"?$(sed 's/[.[\*^$/]/\\&/g' <<< "$2")\"?" "$1" || fail "$1 does not name the URDF $2"; }
mkdir -p "$out"
cd "$work"

[ ! -e "$hidden_source/CMakeLists.txt" ] || fail "the source tree is still visible at $hidden_source"
[ ! -e "$hidden_build/CMakeCache.txt" ] || fail "the build tree is still visible at $hidden_build"
export PATH="$prefix/bin:$PATH"

step "run: a shipped scenario, its files from the moved prefix"
"$tb" run "$data/scenarios/paper/circle_polar.yaml" --quiet --set duration_s=2 --out "$out/run"
names_urdf "$out/run/scenario.resolved.yaml" "$data/models/diffbot.urdf"
# Names as the README gives them, from any folder: found in the data folder.
"$tb" run scenarios/default.yaml --quiet --set duration_s=1 --out "$out/run_default"
names_urdf "$out/run_default/scenario.resolved.yaml" "$data/models/diffbot.urdf"

step "compare: tables, plots and report.html"
"$tb" compare "$data/scenarios/paper/table1.yaml" --quiet --set duration_s=3 --out "$out/compare" 2> "$out/compare.err"
cat "$out/compare.err" >&2
! grep -q failed "$out/compare.err" || fail "compare: $(cat "$out/compare.err")"
ls "$out"/compare/plots/xy.svg >/dev/null || fail "compare wrote no plots"
# The title, the table of both runs, and the plots inlined (what render.report_browser renders).
for section in '<h1>table1' '<h2 id="table">Comparison</h2>' '>polar<' '>lqr<' '<h2 id="plots">Plots</h2>' \
               'id="plot-xy"' '<svg'; do
  has "$out/compare/report.html" "$section"
done

step "report: again, by itself"
rm "$out/compare/report.html"
"$tb" report "$out/compare"
has "$out/compare/report.html" '<h2 id="table">Comparison</h2>'

step "plot"
"$tb" plot "$out/run" --out "$out/plot"
ls "$out"/plot/* >/dev/null || fail "plot wrote nothing"

step "experiment: statistics, verdicts, plots and report"
exp_set=(--set duration_s=2 --set experiment.trials=4 --set plant.model=kinematic)
"$tb" experiment "$data/scenarios/experiments/table1_robustness.yaml" --out "$out/experiment" "${exp_set[@]}" \
  > "$out/experiment.txt"
cat "$out/experiment.txt"
# The printed verdicts ("polar vs lqr, METRIC over 4 paired trials: WORDS"), and paired.csv's, each
# one of the kinds docs/experiments.md lists.
grep -q '^polar vs lqr, max_error_norm_m over 4 paired trials: ' "$out/experiment.txt" ||
  fail "experiment printed no verdict"
/usr/bin/python3 - "$out/experiment/paired.csv" <<'PY' || fail "paired.csv has no verdicts"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
kinds = {"polar better", "lqr better", "equivalent", "inconclusive", "too few trials"}
assert rows and all(r["verdict"] in kinds for r in rows), rows
PY
has "$out/experiment/summary.md" "## Paired comparison"
has "$out/experiment/summary.md" "| verdict |"
ls "$out"/experiment/plots/*.svg >/dev/null || fail "experiment wrote no plots"
has "$out/experiment/report.html" '<h2 id="paired">Paired comparison</h2>'

step "Slurm scripts (each job run here, as Slurm would) and merge"
for task in 0 1; do
  SLURM_ARRAY_TASK_ID=$task SLURM_ARRAY_TASK_COUNT=2 TRACKBENCH="$tb" \
    "$data/scripts/slurm/experiment.sbatch" "$data/scenarios/experiments/table1_robustness.yaml" "$out/slurm" \
    "${exp_set[@]}"
done
TRACKBENCH="$tb" "$data/scripts/slurm/merge.sbatch" "$out/slurm" > /dev/null
for f in trials.csv summary.csv paired.csv summary.md; do
  cmp "$out/experiment/$f" "$out/slurm/merged/$f" || fail "merged $f differs from the one-machine experiment's"
done
"$data/scripts/slurm/submit" --help > "$out/submit_help.txt"
has "$out/submit_help.txt" 'Usage: scripts/slurm/submit'
# submit, with a stand-in sbatch that records what it is given and the program it is told of:
# installed, the job scripts beside it and the prefix's program, with no trackbench on PATH.
mkdir -p "$work/fake-slurm"
cat > "$work/fake-slurm/sbatch" <<'FAKE'
#!/usr/bin/env bash
echo "TRACKBENCH=$TRACKBENCH $*" >> "$FAKE_SBATCH_LOG"
echo 4242
FAKE
chmod +x "$work/fake-slurm/sbatch"
FAKE_SBATCH_LOG="$out/sbatch.log" PATH="$work/fake-slurm:/usr/bin:/bin" \
  "$data/scripts/slurm/submit" "$data/scenarios/experiments/table1_robustness.yaml" "$out/submitted" 2 > /dev/null
has "$out/sbatch.log" "TRACKBENCH=$prefix/bin/trackbench --parsable"
has "$out/sbatch.log" "$data/scripts/slurm/experiment.sbatch $data/scenarios/experiments/table1_robustness.yaml"
has "$out/sbatch.log" "--dependency=afterok:4242"
has "$out/sbatch.log" "$data/scripts/slurm/merge.sbatch"

step "identify, with its plot"
"$tb" run "$data/scenarios/identification/excitation_prbs.yaml" --quiet --set duration_s=4 --out "$out/exc"
"$tb" identify "$out/exc/trajectory.csv" --out "$out/identify" > /dev/null
for f in motor.yaml identification.json identification.png; do
  [ -s "$out/identify/$f" ] || fail "identify did not write $f"
done

step "keys, lqr, bench"
"$tb" keys > "$out/keys.md"
has "$out/keys.md" "k_rho"
"$tb" lqr --model models/motor_paper.yaml --servo --q 0.98 --r 30.2 > "$out/lqr.txt"
[ -s "$out/lqr.txt" ] || fail "lqr printed nothing"
"$tb" bench --repeats 1 --set duration_s=1 > "$out/bench.txt"
has "$out/bench.txt" "real"

step "the board script with the board emulator"
"$data/scripts/identify_board" --emulator --skip-table1 --out "$out/board" --set duration_s=4 > /dev/null
for f in motor.yaml identification.json identification.png; do
  [ -s "$out/board/identification/$f" ] || fail "identify_board did not write identification/$f"
done

step "a C++ plugin built out of tree against the package, with the documented include"
grep -q '#include <trackbench/plugins/plugin.h>' "$data/examples/plugin/polar_plugin.cpp" ||
  fail "the example plugin does not use the documented include"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$data/examples/plugin" -B "$work/plugin" "${generator[@]}" -DCMAKE_CXX_COMPILER="$compiler" \
  -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
cmake --build "$work/plugin" > /dev/null
"$tb" run "$data/examples/plugin/circle_plugin_polar.yaml" --quiet --set duration_s=5 \
  --set "plugins=[$work/plugin/polar_plugin.so]" --out "$out/plugin"
cmp "$out/plugin/trajectory.csv" "$work/from-trees/reference/trajectory.csv" ||
  fail "the out-of-tree plugin's trajectory.csv differs from the build tree's run"

step "find_package(trackbench): a consumer program"
cmake -S "$work/from-trees/consumer" -B "$work/consumer" "${generator[@]}" -DCMAKE_CXX_COMPILER="$compiler" \
  -DCMAKE_PREFIX_PATH="$prefix" \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON > /dev/null
cmake --build "$work/consumer" > /dev/null
# A sanitized build exports its flags with its targets: the consumer is compiled with them untold.
if [ "$sanitized" = 1 ]; then
  for flag in -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer; do
    command_line="$(grep '"command"' "$work/consumer/compile_commands.json" | grep 'main.cpp')"
    grep -qF -- "$flag" <<< "$command_line" ||
      fail "the consumer's main.cpp was not compiled with $flag"
  done
fi
# A program of its own has no installed layout around it: it is told where the data is.
consumer_out="$(TRACKBENCH_DATA_DIR="$data" "$work/consumer/consumer" "$data/scenarios/paper/circle_polar.yaml")"
[ "$consumer_out" = "circle_polar 20000 0.300" ] || fail "consumer printed '$consumer_out'"

step "a .py plugin, and the Python package"
"$tb" run "$data/examples/python/circle_py_polar.yaml" --quiet --set duration_s=5 --out "$out/py"
cmp "$out/py/trajectory.csv" "$work/from-trees/reference/trajectory.csv" ||
  fail "the .py plugin's trajectory.csv differs from the built-in polar's"
# Debian's python3 with the installed folder on its path (and a sanitized build's runtime first).
py() { (cd / && LD_PRELOAD="${TRACKBENCH_TEST_PYTHON_PRELOAD:-}" PYTHONPATH="$prefix/$python_dir" /usr/bin/python3 "$@"); }
module_file="$(py -c 'import trackbench; print(trackbench.__file__)')"
case "$module_file" in "$prefix/$python_dir/trackbench/"*) ;; *) fail "trackbench.__file__ is $module_file" ;; esac
py -c "import trackbench; print(trackbench.load_scenario('$data/scenarios/paper/circle_polar.yaml').resolved_yaml)" \
  > "$out/module_resolved.yaml" || fail "the module did not load a shipped scenario"
names_urdf "$out/module_resolved.yaml" "$data/models/diffbot.urdf"

step "TRACKBENCH_DATA_DIR names another data folder"
cp -r "$data" "$work/other-data"
TRACKBENCH_DATA_DIR="$work/other-data" "$tb" run scenarios/default.yaml --quiet --set duration_s=1 --out "$out/env"
names_urdf "$out/env/scenario.resolved.yaml" "$work/other-data/models/diffbot.urdf"

step "a missing installed file: exit 1, naming the file and where it was looked for"
# expect_install_fault WHAT EXPECTED_TEXT... -- COMMAND...
expect_install_fault() {
  local what="$1"; shift
  local texts=()
  while [ "$1" != "--" ]; do texts+=("$1"); shift; done
  shift
  local rc=0
  "$@" > "$out/fault.out" 2> "$out/fault.err" || rc=$?
  [ "$rc" = 1 ] || fail "$what: exit $rc, expected 1 ($(cat "$out/fault.err"))"
  for t in "${texts[@]}"; do has "$out/fault.err" "$t"; done
  echo "$what: $(head -1 "$out/fault.err")"
}
cp -a "$prefix" "$work/broken"
rm "$work/broken/share/trackbench/scripts/report.py"
expect_install_fault "report.py removed" "scripts/report.py" "$work/broken/share/trackbench/scripts/report.py" -- \
  "$work/broken/bin/trackbench" report "$out/compare"
expect_install_fault "compare without report.py" "$work/broken/share/trackbench/scripts/report.py" -- \
  "$work/broken/bin/trackbench" compare "$data/scenarios/paper/circle_polar.yaml" --quiet --set duration_s=1 \
  --no-plots --out "$out/broken_compare"
rm -r "$work/broken/$python_dir/trackbench"
expect_install_fault "Python package removed" "$work/broken/$python_dir" -- \
  "$work/broken/bin/trackbench" run "$data/examples/python/circle_py_polar.yaml" --quiet --set duration_s=1 \
  --out "$out/broken_py"
rm -r "$work/broken/share/trackbench"
expect_install_fault "data folder removed" "models/diffbot.urdf" "$work/broken/share/trackbench" -- \
  "$work/broken/bin/trackbench" run "$data/scenarios/paper/circle_polar.yaml" --quiet --out "$out/broken_run"

echo "installed copy at $prefix: every check passed"
