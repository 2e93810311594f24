#!/usr/bin/env bash
# rosrun finds exactly one executable of a tool, the main devel space's, whatever the sanitizer and
# fuzz builds (make test-sanitize, make fuzz) have put beside it. rosrun searches the package folder
# with find, skipping only <package>/build/; so those builds must live under build/ (the Makefile's
# ASAN_DEVEL and FUZZ_DEVEL).
#
#   test_rosrun_one.sh SOURCE_DIR
#       In a scratch copy of the package (package.xml and the Makefile), a stand-in executable
#       "evaluate" in the main devel space and in the sanitizer's and the fuzz build's devel spaces, at
#       the places the Makefile gives them: rosrun must run the main one without asking. As a check
#       that the test sees the fault, a fourth copy in <package>/devel-asan (inside the package, outside
#       build/) must make rosrun ask.
#   test_rosrun_one.sh --installed TOOL...
#       In the environment as it is (a devel space sourced, after real builds): rosrun --prefix echo
#       names exactly one executable for each TOOL, under the main devel space.
set -uo pipefail
export PATH=/usr/bin:$PATH  # Debian's python3 for catkin_find and rospack

# The executables rosrun would run for `rosrun neurodyn TOOL` (one per line; its menu when several).
resolve() { rosrun --prefix echo neurodyn "$1" < /dev/null 2>&1; }

if [ "${1:-}" = "--installed" ]; then
  shift
  devel=$(catkin_find --libexec neurodyn 2> /dev/null | head -1)
  [ -n "$devel" ] || { echo "FAIL: no devel space of neurodyn in the environment"; exit 1; }
  fail=0
  for tool in "$@"; do
    out=$(resolve "$tool")
    if [ "$(printf '%s\n' "$out" | wc -l)" -eq 1 ] && [ "$out" = "$devel/$tool" ]; then
      echo "ok: rosrun neurodyn $tool -> $out"
    else
      echo "FAIL: rosrun neurodyn $tool does not find exactly $devel/$tool:"; echo "$out"; fail=1
    fi
  done
  exit $fail
fi

src=${1:?usage: test_rosrun_one.sh SOURCE_DIR | --installed TOOL...}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pkg=$tmp/neurodyn
mkdir -p "$pkg"
cp "$src/package.xml" "$src/Makefile" "$pkg/"
# Where the Makefile puts each devel space (its own variables, evaluated for the scratch package).
read -r devel asan_devel fuzz_devel < <(make -s --no-print-directory -C "$pkg" \
  --eval 'neurodyn-print-devel: ; @echo $(DEVEL) $(ASAN_DEVEL) $(FUZZ_DEVEL)' neurodyn-print-devel)
echo "devel spaces: main $devel, sanitizer $asan_devel, fuzz $fuzz_devel"
for d in "$devel" "$asan_devel" "$fuzz_devel"; do
  case $d in "$pkg"/*) ;; *) echo "FAIL: $d is not inside the package folder $pkg"; exit 1 ;; esac
done

# A devel space as catkin leaves it: the .catkin marker naming the source, the tool in lib/neurodyn.
stand_in() {  # DEVEL NAME
  mkdir -p "$1/lib/neurodyn"
  printf '%s' "$pkg" > "$1/.catkin"
  printf '#!/bin/sh\necho %s\n' "$2" > "$1/lib/neurodyn/evaluate"
  chmod +x "$1/lib/neurodyn/evaluate"
}
stand_in "$devel" main
stand_in "$asan_devel" sanitizer
stand_in "$fuzz_devel" fuzz
export ROS_PACKAGE_PATH=$pkg CMAKE_PREFIX_PATH=$devel ROS_HOME=$tmp/ros_home
unset ROS_MAINTAINER_ROSPACK_CACHE 2> /dev/null || true

out=$(rosrun neurodyn evaluate < /dev/null 2>&1)
if [ "$out" != "main" ]; then
  echo "FAIL: with the sanitizer and fuzz builds in place, rosrun neurodyn evaluate said:"; echo "$out"; exit 1
fi
echo "ok: rosrun neurodyn evaluate runs the main devel space's only ($(resolve evaluate))"

# The check sees the fault: a devel space inside the package but outside build/ makes rosrun ask.
stand_in "$pkg/devel-asan" sanitizer
out=$(resolve evaluate)
if [ "$(printf '%s\n' "$out" | grep -c "/lib/neurodyn/evaluate")" -lt 2 ]; then
  echo "FAIL: the check does not see a second executable in $pkg/devel-asan:"; echo "$out"; exit 1
fi
echo "ok: a devel space at <package>/devel-asan would make rosrun ask:"
printf '%s\n' "$out" | sed 's/^/    /'
