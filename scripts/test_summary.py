#!/usr/bin/env python3
"""One summary over every JUnit XML under a results folder (gtest, rostest, pytest); non-zero on failure.

    python scripts/test_summary.py [RESULTS_DIR] [--no-skips]

With --no-skips (scripts/test.sh, which builds every node first) a skipped test counts as a failure: the tests
skip themselves when a node or tool is missing, and after a full build that is a broken build, not a pass.

rostest writes each test node's results in rosunit-*.xml and wraps them in a rostest-*.xml whose one
test case passes even when test cases of the node fail; so the rosunit files are counted, and a wrapper
only when it failed itself (a test node that crashed or never reported).
"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path


def count(path: Path) -> tuple[int, int, int, list[str], list[str]]:
    """(passed, failed, skipped, names of the failed, names of the skipped) of one results file."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return 0, 1, 0, [f"{path}: unreadable results ({e})"], []
    passed = failed = skipped = 0
    failures, skips = [], []
    for case in root.iter("testcase"):
        name = f"{path.parent.name}/{path.name}: {case.get('classname', '')}.{case.get('name', '')}"
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
            failures.append(name)
        elif case.find("skipped") is not None:
            skipped += 1
            skips.append(name)
        else:
            passed += 1
    # A test binary that crashed leaves a suite with errors but no test cases.
    if passed + failed + skipped == 0 and int(root.get("errors", 0) or 0) + int(root.get("failures", 0) or 0) > 0:
        failed, failures = 1, [f"{path}: the test produced errors and no test cases"]
    return passed, failed, skipped, failures, skips


def main(results: Path, no_skips: bool = False) -> int:
    totals: dict[str, int] = {"passed": 0, "failed": 0, "skipped": 0}
    failures: list[str] = []
    skips: list[str] = []
    files = sorted(results.rglob("*.xml"))
    for path in files:
        p, f, s, failed_names, skipped_names = count(path)
        if path.name.startswith("rostest-"):
            p, s, skipped_names = 0, 0, []
        totals["passed"] += p
        totals["failed"] += f
        totals["skipped"] += s
        failures += failed_names
        skips += skipped_names
    print(f"\ndrumsim test summary ({len(files)} result files)")
    for name in failures:
        print(f"  FAILED {name}")
    for name in skips if no_skips else []:
        print(f"  SKIPPED (after a full build, a failure) {name}")
    if not files:
        print("  no test results were written")
        totals["failed"] += 1
    print(f"{totals['passed']} passed, {totals['failed']} failed, {totals['skipped']} skipped")
    return 1 if totals["failed"] or (no_skips and totals["skipped"]) else 0


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--no-skips"]
    sys.exit(main(Path(args[0] if args else "build/test_results"), "--no-skips" in sys.argv[1:]))
