#!/usr/bin/env bash
# An installed trackbench, used as a new user would, with no way back to the clone it came from:
#   tests/install/installed_copy_test.sh BUILD_DIR SOURCE_DIR prefix   # cmake --install, then moved
#   tests/install/installed_copy_test.sh BUILD_DIR SOURCE_DIR deb      # cpack -G DEB, dpkg-deb -x
# The copy is made in a temporary folder and moved (a relocated prefix); nothing installed may
# name the source or build tree. Then, in a private mount namespace with an empty tmpfs over both
# trees (unshare -m, as root), tests/install/installed_copy_checks.sh runs the commands the README
# and docs show and asserts their outputs. What the checks need from the trees (the build tree's
# reference run, the find_package consumer's sources) is copied out first.
set -euo pipefail
build_dir="$(cd "$1" && pwd)" source_dir="$(cd "$2" && pwd)" mode="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
fail() { echo "installed_copy_test: FAIL: $*" >&2; exit 1; }

work="$(mktemp -d /tmp/trackbench-installed.XXXXXX)"
trap 'rm -rf "$work"' EXIT
case "$work/" in "$source_dir"/*|"$build_dir"/*) fail "the temporary folder $work is inside the trees" ;; esac

# The checks hide the trees with mounts, so they must be able to: say so clearly, never skip.
[ "$(id -u)" = 0 ] || fail "needs root for unshare -m (a private mount namespace hiding the trees)"
unshare -m true 2>/dev/null || fail "unshare -m is not possible here (a container without CAP_SYS_ADMIN?): \
the installed copy cannot be tested with the trees hidden"

# ---- the copy, at a prefix that is then moved ---------------------------------------------------
case "$mode" in
  prefix)
    cmake --install "$build_dir" --prefix "$work/staged" >/dev/null
    mv "$work/staged" "$work/moved"
    prefix="$work/moved"
    python_dir="$(cd "$prefix" && ls -d lib/python3.*/dist-packages)"
    ;;
  deb)
    (cd "$work" && cpack -G DEB --config "$build_dir/CPackConfig.cmake" -B "$work/cpack" >/dev/null)
    deb="$(ls "$work"/cpack/trackbench_*.deb)"
    depends="$(dpkg-deb -f "$deb" Depends)"
    echo "Depends: $depends"
    # The package names in Depends, one a line, without the versions.
    depends_names="$(sed 's/([^)]*)//g; s/,/\n/g; s/ //g' <<< "$depends")"
    depends_on() { grep -qxF -- "$1" <<< "$depends_names"; }
    for p in python3 python3-numpy python3-scipy python3-matplotlib python3-jinja2 fonts-dejavu-core; do
      depends_on "$p" || fail "the package does not depend on $p"
    done
    # Every dependency is a Debian package this machine has (what dpkg -i would check).
    for p in $depends_names; do
      dpkg -s "$p" >/dev/null 2>&1 || fail "Depends names $p, which is not an installed Debian package"
    done
    dpkg-deb -x "$deb" "$work/root"
    # ... and names the package of each shared library a binary in it links.
    while IFS= read -r -d '' f; do
      [ "$(head -c4 "$f" | tr -d '\177\000')" = ELF ] || continue
      for lib in $(readelf -d "$f" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
        # awk reads to the end: an early exit would end ldconfig by SIGPIPE, which pipefail and
        # set -e turn into a silent failure of the whole test when the machine is busy.
        so="$(ldconfig -p | awk -v l="$lib" '$1 == l && so == "" { so = $NF } END { print so }')"
        [ -n "$so" ] || continue  # the dynamic loader itself
        pkg="$(dpkg -S "$(readlink -f "$so")" 2>/dev/null || dpkg -S "$so" 2>/dev/null || true)"
        pkg="${pkg%%:*}"
        [ -n "$pkg" ] || fail "${f#"$work/root"} links $lib ($so), which no Debian package holds"
        depends_on "$pkg" || fail "${f#"$work/root"} links $lib from $pkg, not in Depends"
      done
    done < <(find "$work/root" -type f -print0)
    [ -x "$work/root/usr/bin/trackbench" ] || fail "the package's prefix is not /usr (no usr/bin/trackbench)"
    mv "$work/root" "$work/moved-root"
    prefix="$work/moved-root/usr"
    # Debian's python3 reads /usr/lib/python3/dist-packages: where the package must put the module.
    python_dir=lib/python3/dist-packages
    /usr/bin/python3 -c 'import site, sys; sys.exit("/usr/lib/python3/dist-packages" not in site.getsitepackages())' ||
      fail "this python3 does not read /usr/lib/python3/dist-packages"
    ;;
  *) fail "mode must be prefix or deb, got '$mode'" ;;
esac
[ -f "$prefix/$python_dir/trackbench/__init__.py" ] || fail "no Python package in $prefix/$python_dir"

# ---- nothing installed names the trees -------------------------------------------------------------
if grep -rlaF -e "$source_dir" -e "$build_dir" "$prefix" > "$work/named"; then
  # A build with debug information (the sanitizer build, -g1) names its build folder in the DWARF
  # sections, as a debugger needs it; the rest of each such file must still name neither tree.
  # A Release build has no debug information: every byte is checked.
  if grep -q '^CMAKE_CXX_FLAGS_RELWITHDEBINFO:STRING=.*-g' "$build_dir/CMakeCache.txt" &&
     grep -qx 'CMAKE_BUILD_TYPE:STRING=RelWithDebInfo' "$build_dir/CMakeCache.txt"; then
    while IFS= read -r f; do
      objcopy --strip-debug "$f" "$work/stripped" 2>/dev/null || { echo "$f"; continue; }
      ! grep -qaF -e "$source_dir" -e "$build_dir" "$work/stripped" || echo "$f"
    done < "$work/named" > "$work/named-outside-debug"
    mv "$work/named-outside-debug" "$work/named"
    echo "debug build: the DWARF sections left out of the check"
  fi
  [ ! -s "$work/named" ] || fail "installed files name the source or build tree: $(tr '\n' ' ' < "$work/named")"
fi
while IFS= read -r -d '' f; do
  if [ "$(head -c4 "$f" | tr -d '\177\000')" = ELF ]; then
    rpath="$(readelf -d "$f" | grep -E 'R(UN)?PATH' || true)"
    [ -z "$rpath" ] || case "$rpath" in *"$source_dir"*|*"$build_dir"*) fail "$f: $rpath" ;; esac
  fi
done < <(find "$prefix" -type f -print0)
echo "no installed file names $source_dir or $build_dir; no RPATH into them"

# ---- what the checks need from the trees, copied out ---------------------------------------------
mkdir -p "$work/from-trees"
cp -r "$here/consumer" "$work/from-trees/consumer"
sanitized=0
grep -q '^TRACKBENCH_SANITIZE:BOOL=ON$' "$build_dir/CMakeCache.txt" && sanitized=1
# The plugin and the consumer are compiled by the compiler that built the package (a sanitized
# package's static libraries need that compiler's sanitizer runtime).
compiler="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build_dir/CMakeCache.txt")"
# The build tree's own run of the paper's polar circle: the out-of-tree plugin must give it exactly.
"$build_dir/apps/trackbench" run "$source_dir/scenarios/paper/circle_polar.yaml" --quiet --set duration_s=5 \
  --out "$work/from-trees/reference"

# The leak suppressions of scripts/sanitize are a file of the source tree, which the checks hide.
suppressions="$(tr ':' '\n' <<< "${LSAN_OPTIONS:-}" | sed -n 's/^suppressions=//p')"
if [ -n "$suppressions" ]; then
  cp "$suppressions" "$work/lsan.supp"
  export LSAN_OPTIONS="${LSAN_OPTIONS/"suppressions=$suppressions"/suppressions=$work/lsan.supp}"
fi
cp "$here/installed_copy_checks.sh" "$work/checks.sh"
cd "$work"
unshare -m bash -c '
  set -e
  mount -t tmpfs -o size=1m trackbench-hidden "$2"
  mount -t tmpfs -o size=1m trackbench-hidden "$1" 2>/dev/null || true   # the build tree may be inside
  exec bash "$3/checks.sh" "$4" "$5" "$3" "$6" "$1" "$2" "$7"
' hide "$build_dir" "$source_dir" "$work" "$prefix" "$python_dir" "$sanitized" "$compiler"
