"""Progress bars on terminals that report no width (a pty without a size, COLUMNS unset):
tqdm alone turns the reported 0 columns into an empty line per bar; the runner's bars use
the shutil fallback (COLUMNS, else 80) and print the bar."""

from __future__ import annotations

import fcntl
import os
import pty
import re
import struct
import subprocess
import sys
import termios

import pytest

CHILD = """
from comparison.runner import progress_bar
for label in ("bie:fast", "fem:L1"):
    cb, close = progress_bar(label, 1.0, quiet=False)
    for i in range(1, 5):
        cb(i, i / 4, 3.0 + i)
    close()
print("done")
"""


def _in_pty(rows: int, cols: int, env: dict) -> str:
    """Run CHILD with stdin/stdout/stderr on a pty of the given size; its output."""
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", rows, cols, 0, 0))
    proc = subprocess.Popen(
        [sys.executable, "-c", CHILD],
        stdin=slave,
        stdout=slave,
        stderr=slave,
        env=env,
        close_fds=True,
    )
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # EIO: the child closed its end
            break
        if not data:
            break
        chunks.append(data)
    os.close(master)
    assert proc.wait(timeout=120) == 0
    return b"".join(chunks).decode()


def _lines(text: str) -> list[str]:
    """What stays on screen: per line, the text after its last carriage return."""
    return [ln.rsplit("\r", 1)[-1] for ln in text.replace("\r\n", "\n").split("\n")[:-1]]


@pytest.mark.parametrize("columns, width", [(None, 80), ("110", 110)])
def test_bar_on_a_terminal_without_a_size(columns, width):
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    if columns:
        env["COLUMNS"] = columns
    lines = _in_pty(0, 0, env)
    lines = _lines(lines)
    assert lines[-1] == "done" and len(lines) == 3, lines  # two bars, no empty line
    for label, line in zip(("bie:fast", "fem:L1"), lines):
        assert label in line and "100%" in line and "step=4 a=7.0000" in line, line
        assert re.search(r"\|[\u2588#]{5,}\|", line), line  # the bar itself is drawn
        assert width - 10 < len(line) <= width, (len(line), line)  # and fills the width


def test_bar_follows_a_terminal_that_reports_its_size():
    env = {k: v for k, v in os.environ.items() if k not in ("COLUMNS", "LINES")}
    lines = _lines(_in_pty(30, 120, env))
    assert len(lines) == 3 and all(len(ln) <= 120 for ln in lines)
    assert len(lines[0]) > 100  # the bar fills the wide terminal
