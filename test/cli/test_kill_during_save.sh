#!/usr/bin/env bash
# The process is killed (kill -9) at random moments while it learns and saves, ROUNDS times.
# After each kill the memory file must load and hold at least every view whose save had returned
# ("saved N" printed), at most one more (a save that completed before it could print), and at most
# the one temporary of the save in flight may be left over.
#   test_kill_during_save.sh MEMORY_WRITER [ROUNDS]
set -uo pipefail
writer=$1 rounds=${2:-30}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
file=$tmp/memory.ndynmem
failures=0 acked=0
RANDOM=8
for ((r = 1; r <= rounds; r++)); do
  "$writer" "$file" learn > "$tmp/out" 2>&1 &
  pid=$!
  # 0 to 0.4 s: kills land in the first load, in learning, in write/fsync and around the rename.
  sleep "0.$(printf '%03d' $((RANDOM % 400)))"
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  if grep -q 'load failed' "$tmp/out"; then
    echo "FAILED round $r: the writer could not load: $(cat "$tmp/out")"; failures=$((failures + 1)); break
  fi
  last=$(grep -o 'saved [0-9]*' "$tmp/out" | tail -1 | cut -d' ' -f2)
  [ -n "$last" ] && acked=$last
  check=$("$writer" "$file" check 2>&1)
  if [ $? -ne 0 ] && [ -e "$file" ]; then
    echo "FAILED round $r: the memory does not load after the kill: $check"; failures=$((failures + 1)); break
  fi
  have=$(echo "$check" | sed -n 's/^views //p')
  have=${have:-0}
  stray=$(find "$tmp" -name 'memory.ndynmem.tmp.*' | wc -l)
  if [ "$have" -lt "$acked" ] || [ "$have" -gt $((acked + 1)) ] || [ "$stray" -gt 1 ]; then
    echo "FAILED round $r: $have views in the file, $acked acknowledged, $stray temporaries"
    failures=$((failures + 1)); break
  fi
  acked=$have
done
echo "kill -9 during saves: $((r - 1 < rounds ? r - 1 : rounds)) rounds, $acked views kept, $failures failures"
[ $failures -eq 0 ]
