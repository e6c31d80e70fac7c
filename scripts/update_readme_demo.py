"""Run ``./multiscope demo`` and paste its real output, with commit and machine, into README.md between markers.

The run's ``report.png`` (the paper's Fig. 8 view per poke and the error per poke) is copied to
``docs/demo_report.png`` and shown under the output, with the same commit and machine.

Run: ``python3 scripts/update_readme_demo.py`` (after committing, so the stamped commit is the one described).
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
START, END = "<!-- demo-output:start -->", "<!-- demo-output:end -->"


def main() -> int:
    """Replace the README block between the markers with a fresh demo run."""
    sys.path.insert(0, str(ROOT / "src" / "multiscope_estimator"))
    from multiscope_estimator.bench.provenance import provenance  # noqa: PLC0415

    prov = provenance()  # before this script writes the figure: the commit that ran the demo
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.run(
            [str(ROOT / "multiscope"), "demo", "--out", f"{tmp}/run"],
            capture_output=True,
            text=True,
            check=True,
            cwd=ROOT,
        )
        (ROOT / "docs").mkdir(exist_ok=True)
        shutil.copyfile(f"{tmp}/run/report.png", ROOT / "docs" / "demo_report.png")
    lines = [ln.replace(tmp, "runs") for ln in proc.stdout.splitlines() if not ln.startswith("argv[0]=")]
    block = "\n".join(
        [
            START,
            f"Output of `./multiscope demo` at commit {prov['commit']} on {prov['machine']}, "
            f"{prov['date']} (regenerate with `python3 scripts/update_readme_demo.py`):",
            "",
            "```text",
            *lines,
            "```",
            "",
            "![report.png of this run](docs/demo_report.png)",
            "",
            f"*`report.png` of the run above (commit {prov['commit']}, {prov['machine']}): per poke, the paper's "
            "Fig. 8 view of both objects at their estimates against the truth, and the error per poke.*",
            END,
        ]
    )
    readme = ROOT / "README.md"
    text = readme.read_text(encoding="utf-8")
    head, rest = text.split(START, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(head + block + tail, encoding="utf-8")
    print("\n".join(lines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
