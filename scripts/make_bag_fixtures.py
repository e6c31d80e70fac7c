"""Regenerate the bag fixtures in bags/ with the simulated pipeline (rosbag2 layout, MCAP storage).

Run: ``source scripts/env.sh && python3 scripts/make_bag_fixtures.py`` (it refuses to overwrite existing fixtures).
"""

from __future__ import annotations

import sys
from pathlib import Path

from multiscope_bringup.calibration_bag import CoupledSessionSettings, write_coupled_bag
from multiscope_bringup.sim_pipeline import DemoSettings, run_sim_demo

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = {
    "wrench_5pokes": DemoSettings(tool="wrench", actions=5, noise_percent=0.0, seed=0),
    "hex_key_5pokes_noise5": DemoSettings(tool="hex_key", actions=5, noise_percent=5.0, seed=1),
}

# the paper's cell: encoder noise ~1e-4 rad, ~0.5 mm link errors, a base off by 8/-6/4 mm and 0.5 deg
CALIBRATION = {"calibration_coupled": CoupledSessionSettings(seed=0)}


def main() -> int:
    """Write every fixture that does not exist yet."""
    for name, settings in FIXTURES.items():
        path = ROOT / "bags" / name
        if path.exists():
            print(f"{path} exists, skipped")
            continue
        rows = run_sim_demo(settings, path, lambda r: None)
        size = sum(f.stat().st_size for f in path.iterdir())
        print(f"wrote {path}: {len(rows)} pokes, {size / 1e6:.2f} MB")
    for name, session in CALIBRATION.items():
        path = ROOT / "bags" / name
        if path.exists():
            print(f"{path} exists, skipped")
            continue
        counts = write_coupled_bag(path, session)
        size = sum(f.stat().st_size for f in path.iterdir())
        print(f"wrote {path}: {sum(counts.values())} messages, {size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
