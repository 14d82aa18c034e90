"""Fast Downward's translator as one long-lived process per run, reused by every search.

Why: measured on Spot's task, a translator process costs ~0.12 s of CPU, of which
~0.02 s is translating and the rest is starting Python and importing the translator;
a run of `tasp plan` that learns facts translates once per replan (Spot: three times,
the rooms family: once per fact). The server imports the translator once and then
translates each request in a folder of its own, exactly as the command line does
(``set_options`` + ``main`` of ``fast_downward.translate``, the same arguments), so the
SAS task it writes is the one a fresh process writes.

It stays a separate process, not a thread of ours: the first translation runs while
the main thread builds the world (refine/prefetch.py), and a process runs on the other
core where a thread would wait for the GIL. It lives in its own session, registered
with the hard stop, and is killed at the wall-clock deadline like any Fast Downward
process; it ends by itself when tasp exits (its stdin closes).
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import IO

#: The server: read a folder per line, translate domain.pddl + problem.pddl there into
#: output.sas, answer one JSON line {"code", "output"}. Exit codes are the translator's
#: (31 input error, 20 out of memory); anything else it raises is reported as 1.
_BOOT = r"""
import contextlib, io, json, os, sys
sys.path.insert(0, {bin_dir!r})
sys.argv[0] = 'translate'
from fast_downward.translate import pddl_parser
from fast_downward.translate.main import main
from fast_downward.translate.options import set_options
reply = sys.stdout
for line in sys.stdin:
    folder = line.rstrip('\n')
    buf = io.StringIO()
    code = 0
    try:
        os.chdir(folder)
        with contextlib.redirect_stdout(buf):
            set_options(['domain.pddl', 'problem.pddl', '--sas-file', 'output.sas'])
            main()
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 1
    except pddl_parser.ParseError as exc:
        buf.write(str(exc))
        code = 31
    except MemoryError:
        code = 20
    except BaseException as exc:
        buf.write(repr(exc))
        code = 1
    reply.write(json.dumps({{'code': code, 'output': buf.getvalue()[-4000:]}}) + '\n')
    reply.flush()
"""


class _Server:
    """One translator process; ``translate`` is serialised (the prefetch thread and the
    main thread may both search)."""

    def __init__(self, bin_dir: Path) -> None:
        from tasp_cli import hardstop

        self.bin_dir = bin_dir
        self.lock = threading.Lock()
        self._stack = contextlib.ExitStack()
        cmd = [sys.executable, "-I", "-S", "-c", _BOOT.format(bin_dir=str(bin_dir))]
        with hardstop.critical():   # started and registered for the hard stop at once
            self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=subprocess.DEVNULL, text=True,
                                         start_new_session=True, cwd=os.sep)
            self._stack.enter_context(hardstop.child(self.proc.pid))

    def alive(self) -> bool:
        return self.proc.poll() is None

    def translate(self, folder: str, timeout: float | None) -> tuple[int | None, str]:
        """(exit code, output) of translating in ``folder``; None when the deadline came
        first (the server is then killed)."""
        with self.lock:
            stdin, stdout = self.proc.stdin, self.proc.stdout
            assert stdin is not None and stdout is not None
            try:
                stdin.write(folder + "\n")
                stdin.flush()
            except (BrokenPipeError, OSError):
                self.kill()
                return 1, "the translator process ended"
            line = _read_line(stdout, timeout)
            if line is None:
                self.kill()
                return None, ""
            if not line:
                self.kill()
                return 1, "the translator process ended"
            reply = json.loads(line)
            return int(reply["code"]), str(reply["output"])

    def kill(self) -> None:
        with contextlib.suppress(ProcessLookupError, PermissionError):
            os.killpg(self.proc.pid, signal.SIGKILL)
        with contextlib.suppress(Exception):
            self.proc.wait(timeout=5)
        self._stack.close()


def _read_line(stream: IO[str], timeout: float | None) -> str | None:
    """A line from the server, or None at the timeout (a reader thread: the pipe has no
    timeout of its own, and select does not see text already buffered)."""
    if timeout is None:
        return stream.readline()
    box: list[str] = []
    reader = threading.Thread(target=lambda: box.append(stream.readline()), daemon=True)
    reader.start()
    reader.join(max(timeout, 0.0))
    return box[0] if box else None


_server: _Server | None = None
_server_lock = threading.Lock()


def translate(bin_dir: Path, folder: str, timeout: float | None) -> tuple[int | None, str]:
    """Translate ``folder``/domain.pddl and problem.pddl into ``folder``/output.sas with
    the run's translator process (started on first use, restarted if it died)."""
    global _server
    with _server_lock:
        if _server is None or not _server.alive() or _server.bin_dir != bin_dir:
            if _server is not None:
                _server.kill()
            _server = _Server(bin_dir)
        server = _server
    return server.translate(folder, timeout)


def shutdown() -> None:
    """End the translator process (library callers that want no child left)."""
    global _server
    with _server_lock:
        if _server is not None:
            _server.kill()
            _server = None
