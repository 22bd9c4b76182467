"""Our console scripts as subprocesses of the tests (the venv's, or `python -m` without one)."""
import os
import shutil
import signal
import sys


def console_command(name: str, module: str) -> list[str]:
    exe = shutil.which(name, path=os.path.dirname(sys.executable))
    return [exe] if exe else [sys.executable, "-m", module]


def stop(process, timeout: float = 20.0) -> None:
    """Ctrl-C, then kill if it has not ended within the timeout."""
    process.send_signal(signal.SIGINT)
    try:
        process.wait(timeout=timeout)
    finally:
        process.kill()
