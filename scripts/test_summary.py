#!/usr/bin/python3
"""Counts gtest/rostest/pytest JUnit results under a folder; the last line is always
'N passed, M failed, K skipped'. Under CI=true a skipped test that CI must run (one that needs
the shared folder with the real maps, which CI has beside the clone) counts as failed."""
import glob
import os
import sys
import xml.etree.ElementTree as ET

# Skip reasons of tests CI must run: the real maps are missing (see QUADPLAN_SHARED_DIR).
CI_REQUIRED = ("QUADPLAN_SHARED_DIR", "realmaps", "/shared")


def skip_reason(case):
    sk = case.find("skipped")
    if sk is None:
        return ""
    return " ".join(x for x in (sk.get("message"), sk.text) if x).strip()


def main(folder):
    passed = failed = skipped = 0
    failures, skips = [], []
    in_ci = os.environ.get("CI", "").lower() == "true"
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
                reason = skip_reason(case)
                if in_ci and any(k in reason for k in CI_REQUIRED):
                    failed += 1
                    failures.append(f"{name} (skipped, but CI must run it: {reason})")
                else:
                    skipped += 1
                    skips.append(f"{name}: {reason}" if reason else name)
            else:
                passed += 1
    if not files:
        failures.append(f"no test results found in {folder}")
        failed += 1
    for s in skips:
        print(f"SKIPPED: {s}")
    for f in failures:
        print(f"FAILED: {f}")
    print(f"{passed} passed, {failed} failed, {skipped} skipped")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "build/test_results"))
