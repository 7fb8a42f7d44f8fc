#!/usr/bin/env bash
# Runs every test of uav_fusion_nav: gtest (core), rostest (nodelets, sim), pytest (trainer) and a
# bounded libFuzzer run of each fuzz target (scripts/run_fuzz.sh, UFN_FUZZ_SECONDS per target).
# Sets the machine up first when needed (catkin_ws_setup.sh is idempotent and quick when done).
# Prints per-suite counts and the closing line "N passed, N failed"; exits non-zero when any test
# fails or errors, when a suite ran no test, or when the build fails.
#
# Usage: bash scripts/run_tests.sh     (environment: see catkin_ws_setup.sh; UFN_WS, UFN_VENV;
#        UFN_FUZZ_SECONDS, default 20: seconds per fuzz target, 0 skips the fuzz suite)
set -eo pipefail
REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WS="${UFN_WS:-$REPO/.catkin_ws}"
export UFN_WS="$WS"
export UFN_REQUIRE_ROS=1  # tests of the ROS path fail, not skip, when ROS is missing

bash "$REPO/catkin_ws_setup.sh"

results="$WS/build/uav_fusion_nav/test_results"
rm -rf "$results"
echo
echo "==> [tests] building and running the tests (results in $results)"
set +e
(cd "$WS" && catkin build --no-status --no-deps uav_fusion_nav --make-args tests && \
 catkin build --no-status --no-deps -v uav_fusion_nav --catkin-make-args run_tests) \
  > "$WS/run_tests.log" 2>&1
build_rc=$?
set -e
if [ "$build_rc" -ne 0 ]; then
  tail -n 80 "$WS/run_tests.log"
  echo "!!! [tests] the test build or run failed (rc $build_rc); full log: $WS/run_tests.log"
  echo "0 passed, 1 failed"
  exit 1
fi
# Show what the runners printed (gtest, rostest and pytest summaries) for the log reader.
grep -E '^\[ *(RUN|OK|FAILED|PASSED) *\]|^\[(ROSTEST|ROSUNIT)\]|(passed|failed).* in [0-9.]+s|SUMMARY|^ \* RESULT|^ \* TESTS|^ \* ERRORS|^ \* FAILURES' \
  "$WS/run_tests.log" || true
suites=(gtest rostest pytest)
# The fuzz targets, 20 s each by default (about 2 min in all with the sanitizer build): enough to
# replay the seeds and catch a regression near them; longer runs are by hand (docs/nodelets.md).
fuzz_s="${UFN_FUZZ_SECONDS:-20}"
if [ "$fuzz_s" != 0 ]; then
  echo
  echo "==> [tests] fuzzing each target for $fuzz_s s"
  bash "$REPO/scripts/run_fuzz.sh" "$fuzz_s" || true  # failures are counted from its JUnit file
  suites+=(fuzz)
fi
echo
/usr/bin/python3 "$REPO/scripts/test_summary.py" "$results" "${suites[@]}"
