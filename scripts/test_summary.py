#!/usr/bin/python3
"""Counts gtest/rostest JUnit results under a folder and prints 'N passed, M failed'."""
import glob
import os
import sys
import xml.etree.ElementTree as ET


def main(folder):
    passed = failed = skipped = 0
    failures = []
    files = sorted(glob.glob(os.path.join(folder, "**", "*.xml"), recursive=True))
    for path in files:
        try:
            root = ET.parse(path).getroot()
        except ET.ParseError as e:
            failed += 1
            failures.append(f"{path}: unreadable result file ({e})")
            continue
        cases = list(root.iter("testcase"))
        if not cases and root.get("errors", "0") not in ("0", ""):
            failed += 1
            failures.append(f"{path}: test did not run")
        for case in cases:
            name = ".".join(p for p in (case.get("classname"), case.get("name")) if p)
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                failures.append(name)
            elif case.find("skipped") is not None or case.get("status") == "notrun":
                skipped += 1
            else:
                passed += 1
    if not files:
        failures.append(f"no test results found in {folder}")
        failed += 1
    for f in failures:
        print(f"FAILED: {f}")
    print(f"{passed} passed, {failed} failed" + (f", {skipped} skipped" if skipped else ""))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "build/test_results"))
