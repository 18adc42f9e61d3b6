"""How long the HTML report takes to open in headless Chromium.

    python benchmarks/report_load.py REPORT.html [--repeat 3]

Prints, for each run in a fresh browser profile, the time from navigation
start to the report's first frame drawn (``window.delcheck.loadedMs``, the
page's own clock: reading the file, decoding the arrays, indexing the
triangles, drawing), and the median. Needs selenium and Debian's chromium
and chromium-driver.
"""

from __future__ import annotations

import argparse
import shutil
import statistics
import sys
import tempfile
from pathlib import Path


def open_once(page: Path) -> float:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    for flag in [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--window-size=1200,800",
        f"--user-data-dir={tempfile.mkdtemp(prefix='delcheck-load-')}",
    ]:
        options.add_argument(flag)
    options.binary_location = shutil.which("chromium")
    driver = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=options)
    try:
        driver.set_page_load_timeout(300)
        driver.get(page.resolve().as_uri())
        return float(driver.execute_script("return window.delcheck.loadedMs")) / 1000.0
    finally:
        driver.quit()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("report", type=Path)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    times = []
    for i in range(args.repeat):
        times.append(open_once(args.report))
        print(f"run {i + 1}: {times[-1]:.2f} s to the first frame", flush=True)
    size = args.report.stat().st_size / 1e6
    print(f"{args.report.name} ({size:.0f} MB): median {statistics.median(times):.2f} s to the first frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
