#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, AddressSanitizer + UBSan; not through catkin) and
# runs each for SECONDS_PER_TARGET from its seed corpus in fuzz/corpus/<target>/. Prints per target
# the executions, the corpus size and the crashes; writes a JUnit file (one testcase per target)
# into the test results that scripts/test_summary.py counts (suite "fuzz"); exits non-zero on any
# crash, sanitizer report, time-out or out-of-memory, or when a target does not build.
# See docs/nodelets.md, "Fuzzing".
#
# Usage: bash scripts/run_fuzz.sh [SECONDS_PER_TARGET]   (default 60; environment UFN_WS)
# Needs the catkin package built once (the generated message headers in devel/include).
# Output: $UFN_WS/build_fuzz (binaries, logs/, corpus/ grown from the seeds, artifacts/ with
# crashing inputs; reproduce one with ./build_fuzz/<target> <artifact>).
set -eo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="${UFN_WS:-$REPO/.catkin_ws}"
SECONDS_PER_TARGET="${1:-60}"
TARGETS=(fuzz_pointcloud fuzz_image fuzz_scenario fuzz_sim_config fuzz_manifest)
BUILD="$WS/build_fuzz"
RESULTS="$WS/build/uav_fusion_nav/test_results/uav_fusion_nav"
JUNIT="$RESULTS/fuzz-libfuzzer.xml"
if ! [[ "$SECONDS_PER_TARGET" =~ ^[0-9]+$ ]] || [ "$SECONDS_PER_TARGET" -lt 1 ]; then
  echo "usage: run_fuzz.sh [SECONDS_PER_TARGET >= 1]" >&2
  exit 2
fi
mkdir -p "$BUILD/logs" "$RESULTS"

dict_of() {
  case "$1" in
    fuzz_scenario | fuzz_sim_config) echo "$REPO/fuzz/dict/yaml.dict" ;;
    fuzz_manifest) echo "$REPO/fuzz/dict/json.dict" ;;
  esac
}
xml_escape() { sed -e 's/&/\&amp;/g' -e 's/</\&lt;/g' -e 's/>/\&gt;/g' -e 's/"/\&quot;/g'; }

# One testcase per target: name, seconds, failure text (empty when it passed).
cases=()
write_junit() {
  local n=0 f=0 body=""
  for c in "${cases[@]}"; do
    IFS=$'\t' read -r name secs failure <<<"$c"
    n=$((n + 1))
    body+="  <testcase classname=\"fuzz\" name=\"$name\" time=\"$secs\">"
    if [ -n "$failure" ]; then
      f=$((f + 1))
      body+="<failure message=\"$(printf '%s' "$failure" | xml_escape)\"/>"
    fi
    body+=$'</testcase>\n'
  done
  printf '<?xml version="1.0" encoding="UTF-8"?>\n<testsuite name="fuzz" tests="%d" failures="%d" errors="0">\n%s</testsuite>\n' \
    "$n" "$f" "$body" >"$JUNIT"
}

echo "==> [fuzz] building the targets in $BUILD (log: $BUILD/logs/build.log)"
build_ok=1
if ! command -v clang++ >/dev/null; then
  echo "!!! [fuzz] clang++ not found (catkin_ws_setup.sh installs clang and libclang-rt-14-dev)"
  build_ok=0
elif ! { cmake -S "$REPO/fuzz" -B "$BUILD" -DCMAKE_CXX_COMPILER=clang++ \
           -DUFN_DEVEL_INCLUDE="$WS/devel/include" && \
         cmake --build "$BUILD" -- -j"$(nproc)"; } >"$BUILD/logs/build.log" 2>&1; then
  tail -n 30 "$BUILD/logs/build.log"
  echo "!!! [fuzz] the build failed; full log: $BUILD/logs/build.log"
  build_ok=0
fi
if [ "$build_ok" = 0 ]; then
  for t in "${TARGETS[@]}"; do cases+=("$t"$'\t'0$'\t'"not built (see $BUILD/logs/build.log)"); done
  write_junit
  exit 1
fi

echo "==> [fuzz] running each target for ${SECONDS_PER_TARGET} s"
printf '%-16s %12s %10s %8s  %s\n' target executions corpus crashes result
failed=0
for t in "${TARGETS[@]}"; do
  corpus="$BUILD/corpus/$t"
  artifacts="$BUILD/artifacts/$t"
  scratch="$BUILD/tmp/$t"
  log="$BUILD/logs/$t.log"
  mkdir -p "$corpus" "$artifacts" "$scratch"
  rm -f "$artifacts"/*
  args=(-max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
        -artifact_prefix="$artifacts/")
  dict="$(dict_of "$t")"
  [ -n "$dict" ] && args+=(-dict="$dict")
  start=$(date +%s)
  set +e
  # New inputs go to the first corpus directory (the build's); the seeds in the repository stay.
  TMPDIR="$scratch" "$BUILD/$t" "${args[@]}" "$corpus" "$REPO/fuzz/corpus/${t#fuzz_}" >"$log" 2>&1
  rc=$?
  set -e
  secs=$(($(date +%s) - start))
  rm -rf "${scratch:?}"/*
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  size=$(find "$corpus" -type f | wc -l)
  found=$(find "$artifacts" -type f | wc -l)
  failure=""
  if [ "$rc" -ne 0 ] || [ "$found" -ne 0 ]; then
    what=$(grep -m 1 -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|terminate called' "$log" || true)
    failure="rc $rc: ${what:-see the log}; input: $(find "$artifacts" -type f | head -n 1); log: $log"
    failed=$((failed + 1))
  fi
  result=ok
  [ -n "$failure" ] && result=FAILED
  printf '%-16s %12s %10s %8s  %s\n' "$t" "${execs:-?}" "$size" "$found" "$result"
  [ -n "$failure" ] && echo "    $failure"
  cases+=("$t"$'\t'"$secs"$'\t'"$failure")
done
write_junit
echo "fuzz: $((${#TARGETS[@]} - failed)) passed, $failed failed (results in $JUNIT)"
[ "$failed" -eq 0 ]
