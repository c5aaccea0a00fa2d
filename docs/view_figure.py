"""Draws docs/img/view.png, the screenshot of docs/concepts/view.md: the page of
``deltaph view examples/cycle_two_picks.toml`` opened in headless Chromium at t = 0.15 s.

Run ``python docs/view_figure.py`` (needs an installed deltaph and chromium) after a change of the
viewer; the PNG is committed so that building the site needs neither. The tests take the same
kind of screenshot (tests/test_view.py) and check it.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from deltaph.view import scene_of_config, write_html

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        print("needs chromium (apt-get install chromium)", file=sys.stderr)
        return 1
    out = ROOT / "docs" / "img" / "view.png"
    with tempfile.TemporaryDirectory() as tmp:
        page = write_html(scene_of_config(ROOT / "examples" / "cycle_two_picks.toml"), Path(tmp) / "cell.html")
        cmd = [chromium, "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", f"--screenshot={out}"]
        cmd += ["--window-size=1000,720", "--virtual-time-budget=5000", page.as_uri() + "#t=0.15"]
        subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    print(f"wrote {out} ({out.stat().st_size / 1024:.0f} kB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
