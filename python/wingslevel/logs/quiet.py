"""Silence the log parsers (pymavlink, pyulog), which print as they read."""

from __future__ import annotations

import contextlib
import io
import os
import sys
import tempfile
from collections.abc import Iterator


@contextlib.contextmanager
def _quiet() -> Iterator[io.StringIO]:
    """Silence pymavlink's prints (Python and C level) and collect the Python ones."""
    buf = io.StringIO()
    saved: list[int] = []
    tmp = None
    try:
        try:
            sys.stdout.flush()
            sys.stderr.flush()
            tmp = tempfile.TemporaryFile()
            for fd in (1, 2):
                saved.append(os.dup(fd))
                os.dup2(tmp.fileno(), fd)
        except (OSError, ValueError):  # pragma: no cover - no real fds (some IDEs)
            saved = []
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
            yield buf
    finally:
        for fd, old in zip((1, 2), saved, strict=False):
            os.dup2(old, fd)
            os.close(old)
        if tmp is not None:
            tmp.close()
