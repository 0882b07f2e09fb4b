#!/usr/bin/env bash
# Set-up, then every test: gtest and rostest (catkin run_tests, each rostest on its own private master
# on 127.0.0.1) and pytest in the venv; then one summary. Non-zero exit on any failure.
set -uo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"
bash scripts/setup.sh || exit 1
drumsim_source_workspace

results=build/test_results
rm -rf "$results"
mkdir -p "$results"

drumsim_log "gtest and rostest (catkin run_tests)"
catkin_make -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 run_tests -j1 \
  > build/run_tests.log 2>&1
run_tests_rc=$?   # catkin's run_tests fails on a build or launch error, not on a failed test
grep -E '^\[ *(OK|FAILED|PASSED) *\]|^\[ROSTEST\]|^ \* |FAILURE|ERROR:' build/run_tests.log | grep -v '^\[ *OK' || true

drumsim_log "pytest"
mapfile -t pytest_dirs < <(find src -path "*/test" -type d | sort)
pytest_dirs+=(test)   # the workspace's own: set-up, dependencies, scripts
python -m pytest -q -p no:cacheprovider -W ignore::DeprecationWarning --junitxml="$results/pytest.xml" "${pytest_dirs[@]}"
pytest_rc=$?
[ "$pytest_rc" -eq 5 ] && pytest_rc=0   # no Python tests collected is not a failure

python scripts/test_summary.py "$results" --no-skips   # everything is built: a skipped test is a broken build
summary_rc=$?
if [ "$run_tests_rc" -ne 0 ]; then
  tail -n 40 build/run_tests.log >&2
  drumsim_log "catkin run_tests failed (exit $run_tests_rc) before every gtest and rostest could run: build/run_tests.log"
fi
[ "$summary_rc" -eq 0 ] && [ "$pytest_rc" -eq 0 ] && [ "$run_tests_rc" -eq 0 ]
