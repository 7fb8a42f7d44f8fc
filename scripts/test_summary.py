#!/usr/bin/python3
"""Counts the JUnit results of each suite and prints the closing line "N passed, N failed".

Usage: test_summary.py RESULTS_DIR SUITE...
(a suite is a result-file prefix: gtest, rostest, pytest, fuzz)

rostest writes two files per test node: rostest-*.xml with one case for the node as a whole and
rosunit-*.xml with the node's own test cases. The rostest suite counts the node's cases, plus a
failure for each node whose rostest-*.xml failed without a matching failed case (a crash, a
time-out).

Exits 1 when any test failed or errored, or when a named suite ran no test.
"""

import sys
import xml.etree.ElementTree as ET
from pathlib import Path


def count(path: Path):
    """(passed, failed, skipped, failed test names) of one JUnit XML file. An unreadable file is
    one failure: a test node killed mid-run (e.g. when a required node died and roslaunch shut
    down) leaves its rosunit-*.xml empty, which rostest itself reports as a success."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return 0, 1, 0, [f"unreadable results ({e}): the test node did not finish"]
    cases = root.iter("testcase")
    passed = failed = skipped = 0
    names = []
    for case in cases:
        if case.find("failure") is not None or case.find("error") is not None:
            failed += 1
            names.append(f"{case.get('classname', '')}.{case.get('name', '')}")
        elif case.find("skipped") is not None:
            skipped += 1
        else:
            passed += 1
    return passed, failed, skipped, names


def main(argv):
    results, suites = Path(argv[1]), argv[2:]
    total_p = total_f = total_s = 0
    empty = []
    for suite in suites:
        prefix = "rosunit" if suite == "rostest" else suite
        files = sorted(results.rglob(f"{prefix}-*.xml"))
        p = f = s = 0
        for path in files:
            cp, cf, cs, names = count(path)
            p, f, s = p + cp, f + cf, s + cs
            for n in names:
                print(f"  FAILED [{suite}] {path.name}: {n}")
        if suite == "rostest":
            for path in sorted(results.rglob("rostest-*.xml")):
                _, cf, _, names = count(path)
                if cf and f == 0:
                    f += cf
                    for n in names:
                        print(f"  FAILED [{suite}] {path.name}: {n}")
        print(f"{suite}: {p} passed, {f} failed, {s} skipped ({len(files)} result files)")
        if p + f == 0:
            empty.append(suite)
        total_p, total_f, total_s = total_p + p, total_f + f, total_s + s
    for suite in empty:
        print(f"  ERROR: suite '{suite}' ran no test")
    fails = total_f + len(empty)
    print(f"{total_p} passed, {fails} failed" + (f", {total_s} skipped" if total_s else ""))
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
