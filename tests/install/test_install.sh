#!/usr/bin/env bash
# The installed hopper, away from the tree it was built in: `cmake --install` into a
# temporary prefix, the prefix moved elsewhere (the install path is gone), run from a
# folder outside the tree. It must find its figures, tolerance sets and scenes in
# BIN/../share/hopper (`hopper paths` says which folder and why), run a shipped scene, plot
# it, compare it with itself by a tolerance set's name; nothing under the source or build
# folder is touched (strace), and a package removed from the installed copy breaks
# `hopper plot` even though the source tree still has it. Then HOPPER_DATA_DIR, the
# source-tree fallback, and the .deb that `cpack -G DEB` makes (file list, depends, and
# its unpacked hopper finding its own data).
# Usage: test_install.sh BUILD_DIR
set -u
build=$(realpath "$1")
src=$(realpath "$(dirname "$0")/../..")
cd "$src"
EXPECT_REGEX=1
source tests/harness.sh
unset HOPPER_DATA_DIR
export OMP_WAIT_POLICY=PASSIVE
has() { [ -e "$1" ] && ok || bad "$1 is missing"; }

# --- install, then move the prefix: the baked install path no longer exists --------------
expect 0 "" -- cmake --install "$build" --prefix "$tmp/staged"
mkdir -p "$tmp/moved" "$tmp/work"
cp -a "$tmp/staged" "$tmp/moved/prefix" && rm -rf "$tmp/staged"
p="$tmp/moved/prefix"
share="$p/share/hopper"
hopper="$p/bin/hopper"
has "$hopper"
has "$share/python/hopperplot/plot.py"
has "$share/python/hopperplot/compare_plots.py"
for d in tolerances scenes; do  # every shipped set and scene, nothing else
  want=$(cd "data/$d" && ls *.toml | tr '\n' ' ')
  got=$(cd "$share/$d" && ls | tr '\n' ' ')
  [ "$want" = "$got" ] && ok || bad "$d installed: '$got' (wanted '$want')"
done
ls -R "$share" | grep -q __pycache__ && bad "__pycache__ installed" || ok
cd "$tmp/work"

# --- which data folder: the one next to the binary -----------------------------------------
expect 0 "^data: $share (installed)$" -- "$hopper" paths
expect 0 "^python: $share/python$" -- "$hopper" paths
expect 0 "^tolerances: $share/tolerances$" -- "$hopper" paths

# --- run a shipped scene, plot it, compare it with itself: all from the moved prefix ------
# two_grains: a head-on collision at 1 m/s, e = 0.5; 20000 steps of two grains.
expect 0 "" -- "$hopper" run "$share/scenes/two_grains.toml" --out run --quiet
has run/results.json
# The installed scene is the shipped file, and the installed binary reproduces the build
# tree's run of it bit for bit (identical: every sample of every series).
cmp -s "$share/scenes/two_grains.toml" "$src/data/scenes/two_grains.toml" && ok || bad "installed two_grains.toml differs"
expect 0 "" -- "$build/hopper" run "$src/data/scenes/two_grains.toml" --out tree_run --quiet
expect 0 "PASS" -- "$hopper" compare run tree_run --tolerances identical
# A free scene has snapshots, no flow: the species snapshot is its figure.
expect 0 "wrote run/snapshot_species.png (1050 x 900 px)" -- "$hopper" plot run
head -c 8 run/snapshot_species.png | od -An -c | grep -q "P   N   G" && ok || bad "run/snapshot_species.png is not a PNG"
expect 0 "^tolerances: $share/tolerances/identical.toml (given by --tolerances)$" -- "$hopper" compare run run --tolerances identical
# regression.toml has no rule for two_grains' only metric (a series): judged nothing, exit 3.
expect 3 "^tolerances: $share/tolerances/regression.toml (default" -- "$hopper" compare run run
expect 2 "$share/tolerances/no_such_set.toml: no such tolerance file" -- "$hopper" compare run run --tolerances no_such_set

# --- the source and build folders are not touched (every file syscall, children too) -------
if command -v strace >/dev/null; then
  rm -f run/*.png
  expect 0 "" -- strace -f -qq -e trace=%file -o "$tmp/trace" "$hopper" plot run
  expect 0 "" -- strace -f -qq -e trace=%file -o "$tmp/trace2" "$hopper" compare run run --tolerances identical
  cat "$tmp/trace2" >>"$tmp/trace"
  grep -q "\"$share/python/hopperplot/plot.py\"" "$tmp/trace" && ok || bad "strace: plot.py not read from $share"
  grep -q "\"$share/tolerances/identical.toml\"" "$tmp/trace" && ok || bad "strace: identical.toml not read from $share"
  if grep -E "\"($src|$build)[/\"]" "$tmp/trace" | head -3 | grep .; then bad "the installed hopper touched the tree"; else ok; fi
else
  echo "note: no strace; the file-access check is skipped (the package check below still runs)"
fi
# A figure module removed from a second copy: `hopper plot` fails there, so the source
# tree's package (still complete) is not what it imports.
cp -a "$p" "$tmp/broken"
rm "$tmp/broken/share/hopper/python/hopperplot/plot.py"
expect 1 "No module named hopperplot.plot" -- "$tmp/broken/bin/hopper" plot run

# --- HOPPER_DATA_DIR overrides; a wrong one is an error, not a silent fallback -------------
expect 0 "^data: $src (HOPPER_DATA_DIR)$" -- env HOPPER_DATA_DIR="$src" "$hopper" paths
expect 0 "^python: $src/scripts$" -- env HOPPER_DATA_DIR="$src" "$hopper" paths
expect 0 "^tolerances: $share/tolerances$" -- env HOPPER_DATA_DIR="$share" "$tmp/broken/bin/hopper" paths
expect 2 "HOPPER_DATA_DIR=$tmp/nothing: not a hopper data folder" -- env HOPPER_DATA_DIR="$tmp/nothing" "$hopper" paths
expect 2 "HOPPER_DATA_DIR=$tmp/nothing: not a hopper data folder" -- env HOPPER_DATA_DIR="$tmp/nothing" "$hopper" plot run
# --- no share folder next to the binary: the build-time source tree (running from build/) --
mkdir -p "$tmp/bare/bin" && cp "$hopper" "$tmp/bare/bin/"
expect 0 "^data: $src (source tree)$" -- "$tmp/bare/bin/hopper" paths
expect 0 "^data: $src (source tree)$" -- "$build/hopper" paths

# --- the .deb: files under /usr, the depends, and its hopper finds its own data -------------
expect 0 "" -- cpack -G DEB --config "$build/CPackConfig.cmake" -B "$tmp/deb"
deb=$(ls "$tmp"/deb/hopper_*_amd64.deb 2>/dev/null | head -1)
if [ -n "$deb" ]; then
  ok
  dpkg-deb -c "$deb" >"$tmp/deb_files"
  for f in ./usr/bin/hopper ./usr/share/hopper/python/hopperplot/plot.py ./usr/share/hopper/tolerances/identical.toml \
    ./usr/share/hopper/scenes/default.toml; do
    grep -q " $f\$" "$tmp/deb_files" && ok || bad "$f not in the .deb"
  done
  dpkg-deb -f "$deb" Depends | grep -q "libbox2d2.*python3-matplotlib" && ok || bad "Depends: $(dpkg-deb -f "$deb" Depends)"
  dpkg-deb -x "$deb" "$tmp/unpacked"
  expect 0 "^data: $tmp/unpacked/usr/share/hopper (installed)$" -- "$tmp/unpacked/usr/bin/hopper" paths
else
  bad "cpack wrote no hopper_*_amd64.deb: $(ls "$tmp/deb")"
fi
finish
