"""scripts/test_summary.py: the closing line 'N passed, M failed, K skipped', and in CI
(CI=true) a skipped test that CI must run (real maps missing) fails the run."""
import os
import subprocess
import sys

from conftest import SCRIPTS

XML = """<testsuites><testsuite name="unit">
<testcase classname="A" name="ok"/>
<testcase classname="A" name="bad"><failure message="boom"/></testcase>
<testcase classname="A" name="opt"><skipped message="optional tool missing"/></testcase>
<testcase classname="B" name="real"><skipped message="no /x/shared/realmaps/ (QUADPLAN_SHARED_DIR)"/></testcase>
</testsuite></testsuites>"""


def summary(folder, ci):
    env = {k: v for k, v in os.environ.items() if k != "CI"}
    if ci:
        env["CI"] = "true"
    return subprocess.run([sys.executable, os.path.join(SCRIPTS, "test_summary.py"), str(folder)],
                          capture_output=True, text=True, env=env, timeout=60)


def test_summary_counts_skips_and_ci_requires_real_maps(tmp_path):
    (tmp_path / "r.xml").write_text(XML)
    r = summary(tmp_path, ci=False)
    assert r.stdout.splitlines()[-1] == "1 passed, 1 failed, 2 skipped"
    assert "SKIPPED: B.real" in r.stdout and r.returncode == 1
    r = summary(tmp_path, ci=True)
    assert r.stdout.splitlines()[-1] == "1 passed, 2 failed, 1 skipped"
    assert "FAILED: B.real (skipped, but CI must run it" in r.stdout
    (tmp_path / "r.xml").write_text(XML.replace('<failure message="boom"/>', ""))
    r = summary(tmp_path, ci=False)
    assert r.stdout.splitlines()[-1] == "2 passed, 0 failed, 2 skipped" and r.returncode == 0
    r = summary(tmp_path, ci=True)
    assert r.returncode == 1
    (tmp_path / "r.xml").unlink()
    r = summary(tmp_path, ci=False)
    assert r.stdout.splitlines()[-1] == "0 passed, 1 failed, 0 skipped"
