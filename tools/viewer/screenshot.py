#!/usr/bin/python3
"""The README's picture of the episode viewer, from a real episode.

    /usr/bin/python3 tools/viewer/screenshot.py [--build build] [--out docs/images/viewer.png]
                     [--seed 1] [--frame 6]

Starts rbplan-server from the build tree on a free loopback port, plays one
rbplan-sim episode (unary mode, the plans' trees to depth 2 at the shown
step) into a viewer page, opens it in headless Chromium, steps to --frame
with the arrow keys, and saves the screenshot. Fails if the page logs an
error or the PNG is 200 KB or more (the README's budget).
"""

from __future__ import annotations

import argparse
import os
import re
import select
import signal
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from chromium_cdp import Chromium  # noqa: E402

MAX_BYTES = 200 * 1024


def first_line(process: subprocess.Popen, timeout: float) -> str:
    deadline = time.monotonic() + timeout
    line = b""
    while not line.endswith(b"\n"):
        if time.monotonic() > deadline:
            raise RuntimeError("rbplan-server printed no address in time")
        ready, _, _ = select.select([process.stdout], [], [], 1.0)
        if ready:
            chunk = os.read(process.stdout.fileno(), 1)
            if not chunk:
                raise RuntimeError(f"rbplan-server exited ({process.poll()})")
            line += chunk
    return line.decode().strip()


def main() -> int:
    root = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    parser = argparse.ArgumentParser()
    parser.add_argument("--build", default=os.path.join(root, "build"))
    parser.add_argument("--out", default=os.path.join(root, "docs", "images", "viewer.png"))
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--frame", type=int, default=6)
    args = parser.parse_args()

    server = subprocess.Popen([os.path.join(args.build, "server", "rbplan-server"), "--host",
                               "127.0.0.1", "--port", "0", "--metrics-port=-1"],
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    try:
        address = re.search(r"listening on (\S+)", first_line(server, 20)).group(1)
        with tempfile.TemporaryDirectory(prefix="rbplan-screenshot-") as work:
            html = os.path.join(work, "episode.html")
            subprocess.run([os.path.join(args.build, "sim", "rbplan-sim"), f"--server={address}",
                            f"--seed={args.seed}", "--iterations=100", "--mode=unary",
                            "--tree_depth=2", f"--tree_steps={args.frame + 1}",
                            "--progress=false", f"--html={html}"],
                           check=True, timeout=120, stdout=subprocess.DEVNULL)
            with Chromium() as browser:
                page = browser.open_page("file://" + html, width=1280, height=860)
                for _ in range(args.frame):
                    page.press("ArrowRight")
                png = page.screenshot()
                if page.errors:
                    print(f"screenshot: the page logged errors: {page.errors}", file=sys.stderr)
                    return 1
    finally:
        server.send_signal(signal.SIGTERM)
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
    if len(png) >= MAX_BYTES:
        print(f"screenshot: {len(png)} bytes, over the README's {MAX_BYTES}", file=sys.stderr)
        return 1
    os.makedirs(os.path.dirname(os.path.abspath(args.out)), exist_ok=True)
    with open(args.out, "wb") as f:
        f.write(png)
    print(f"screenshot: {args.out} ({len(png) // 1024} KB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
