#!/usr/bin/env bash
# Formatting and lint of the whole tree, as CI checks them:
#   scripts/lint.sh          report every difference and problem; non-zero exit if there is any
#   scripts/lint.sh --fix    rewrite the sources in the configured style first (clang-format, ruff format and
#                            ruff's safe fixes), then report what is left
# C++: clang-format (.clang-format). Python: ruff check and ruff format (pyproject.toml), on the *.py files and
# the Python scripts without a suffix. Packages: catkin_lint (its errors fail; warnings are listed).
# Set-up installs the tools (clang-format and catkin-lint from Debian, ruff into the venv: deps/rosdep.yaml).
set -euo pipefail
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
  read -r shebang < "$f" || true
  [[ $shebang == '#!'*python* ]] && py+=("$f")
done < <(git ls-files 'src/*/scripts/*' 'src/*/nodes/*' | grep -v '\.[a-z]*$')

# Every check runs, whatever the one before found; the differences go to build/lint/ and their start is shown.
failed=()
logs=build/lint
mkdir -p "$logs"
if [ "$fix" = 1 ]; then
  drumsim_step "formatting the tree (clang-format -i, ruff check --fix, ruff format)"
  clang-format -i "${cpp[@]}"
  ruff check --fix -q "${py[@]}" || true   # what it cannot fix is reported below
  ruff format -q "${py[@]}"
fi

drumsim_step "clang-format: ${#cpp[@]} C++ files" "$logs/clang-format.txt"
if ! clang-format --dry-run -Werror "${cpp[@]}" > "$logs/clang-format.txt" 2>&1; then
  sed -n '1,60p' "$logs/clang-format.txt"
  failed+=("clang-format (scripts/lint.sh --fix formats; every difference: $logs/clang-format.txt)")
fi

drumsim_step "ruff check and ruff format: ${#py[@]} Python files"
ruff check --output-format concise "${py[@]}" || failed+=("ruff check")
ruff format --check "${py[@]}" || failed+=("ruff format (scripts/lint.sh --fix formats)")

drumsim_step "catkin_lint: the packages under src/" "$logs/catkin_lint.txt"
lint_rc=0
catkin_lint --offline -W1 --color never src > "$logs/catkin_lint.txt" 2>&1 || lint_rc=$?
grep -v 'rosdep' "$logs/catkin_lint.txt" || true   # its warnings are shown; only its errors fail
[ "$lint_rc" -eq 0 ] || failed+=("catkin_lint")

if [ ${#failed[@]} -gt 0 ]; then
  drumsim_log "lint failed: $(IFS=,; echo "${failed[*]}" | sed 's/,/, /g')"
  exit 1
fi
drumsim_log "lint: clean"
