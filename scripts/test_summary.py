#!/usr/bin/env python3
"""One summary over every JUnit XML under a results folder (gtest, rostest, pytest); non-zero on failure.

rostest writes each test node's results in rosunit-*.xml and wraps them in a rostest-*.xml whose one
test case passes even when test cases of the node fail; so the rosunit files are counted, and a wrapper
only when it failed itself (a test node that crashed or never reported).
"""
import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Dict, List, Tuple


def count(path: Path) -> Tuple[int, int, int, List[str]]:
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return 0, 1, 0, [f"{path}: unreadable results ({e})"]
    passed = failed = skipped = 0
    failures = []
    for case in root.iter("testcase"):
        name = f"{case.get('classname', '')}.{case.get('name', '')}"
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
            failures.append(f"{path.parent.name}/{path.name}: {name}")
        elif case.find("skipped") is not None:
            skipped += 1
        else:
            passed += 1
    # A test binary that crashed leaves a suite with errors but no test cases.
    if passed + failed + skipped == 0 and int(root.get("errors", 0) or 0) + int(root.get("failures", 0) or 0) > 0:
        failed, failures = 1, [f"{path}: the test produced errors and no test cases"]
    return passed, failed, skipped, failures


def main(results: Path) -> int:
    totals: Dict[str, int] = {"passed": 0, "failed": 0, "skipped": 0}
    failures: List[str] = []
    files = sorted(results.rglob("*.xml"))
    for path in files:
        p, f, s, names = count(path)
        if path.name.startswith("rostest-"):
            p = s = 0
        totals["passed"] += p
        totals["failed"] += f
        totals["skipped"] += s
        failures += names
    print(f"\ndrumsim test summary ({len(files)} result files)")
    for name in failures:
        print(f"  FAILED {name}")
    if not files:
        print("  no test results were written")
        totals["failed"] += 1
    print(f"{totals['passed']} passed, {totals['failed']} failed, {totals['skipped']} skipped")
    return 1 if totals["failed"] else 0


if __name__ == "__main__":
    sys.exit(main(Path(sys.argv[1] if len(sys.argv) > 1 else "build/test_results")))
