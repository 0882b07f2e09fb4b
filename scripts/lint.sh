#!/usr/bin/env bash
# Formatting and lint of the whole tree, as CI checks them:
#   scripts/lint.sh          report every difference and problem; non-zero exit if there is any
#   scripts/lint.sh --fix    rewrite the sources in the configured style first (clang-format, ruff format and
#                            ruff's safe fixes), then report what is left
# C++: clang-format (.clang-format). Python: ruff check and ruff format (pyproject.toml), on the *.py files and
# the Python scripts without a suffix. Packages: catkin_lint (its errors fail; warnings are listed).
# Set-up installs the tools (clang-format and catkin-lint from Debian, ruff into the venv: deps/rosdep.yaml).
set -uo pipefail
source "$(dirname "$0")/env.sh"
cd "$DRUMSIM_ROOT"

fix=0
case ${1:-} in
  "") ;;
  --fix) fix=1 ;;
  -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) drumsim_die "unknown option '$1' (scripts/lint.sh --help)" ;;
esac
for tool in clang-format ruff catkin_lint; do
  command -v "$tool" > /dev/null || drumsim_die "$tool is not installed: run scripts/setup.sh"
done

mapfile -t cpp < <(git ls-files '*.cpp' '*.h' '*.hpp')
mapfile -t py < <(git ls-files '*.py')
while IFS= read -r f; do
  head -n 1 "$f" | grep -q '^#!.*python' && py+=("$f")
done < <(git ls-files 'src/*/scripts/*' 'src/*/nodes/*' | grep -v '\.[a-z]*$')

failed=()
if [ "$fix" = 1 ]; then
  clang-format -i "${cpp[@]}"
  ruff check --fix -q "${py[@]}" || true
  ruff format -q "${py[@]}"
fi

drumsim_log "clang-format: ${#cpp[@]} C++ files"
clang-format --dry-run -Werror "${cpp[@]}" 2>&1 | head -n 60 || true
clang-format --dry-run -Werror "${cpp[@]}" > /dev/null 2>&1 || failed+=("clang-format (scripts/lint.sh --fix formats)")

drumsim_log "ruff check and ruff format: ${#py[@]} Python files"
ruff check --output-format concise "${py[@]}" || failed+=("ruff check")
ruff format --check "${py[@]}" || failed+=("ruff format (scripts/lint.sh --fix formats)")

drumsim_log "catkin_lint: the packages under src/"
lint_out=$(catkin_lint --offline -W1 --color never src 2>&1)
lint_rc=$?
grep -v 'rosdep' <<<"$lint_out"
[ "$lint_rc" -eq 0 ] || failed+=("catkin_lint")

if [ ${#failed[@]} -gt 0 ]; then
  drumsim_log "lint failed: $(IFS=,; echo "${failed[*]}" | sed 's/,/, /g')"
  exit 1
fi
drumsim_log "lint: clean"
