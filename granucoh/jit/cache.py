"""Where generated kernels live, and compiling them in the open.

A generated kernel is a Python file named after the hash of its source, in the kernel
cache (``$GRANUCOH_CACHE_DIR``, else ``~/.cache/granucoh``, one folder per granucoh and
numba version and version of the shared compiled code); numba keeps its machine code beside it (``cache=True``), so every later
process — the test suite included — loads it in a fraction of a second. A file is written
once and never rewritten (numba's cache is keyed on the file's time stamp).

The first use of a kernel compiles it: that takes seconds, so it says so on standard error
("compiling the fast path ..., about N s", then the seconds as they pass, on a terminal),
and it runs in a thread while the main thread waits, so that Ctrl-C interrupts it at once
(the command line then exits 130; the half-compiled kernel is simply compiled again next
time). How long compiles take on this machine is remembered for the next estimate.
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import json
import os
import secrets
import sys
import threading
import time
from pathlib import Path

__all__ = ["directory", "load", "compile_in_the_open", "COMPILE_GUESS"]

#: the estimate of a first compile before this machine has timed one (s)
COMPILE_GUESS = 10.0
_LOCK = threading.RLock()
_MODULES: dict = {}


def _after_fork() -> None:
    global _LOCK
    _LOCK = threading.RLock()  # a thread of the parent may have held it


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_after_fork)


def directory() -> Path:
    """The kernel cache folder of this granucoh and numba (made if missing)."""
    from importlib import metadata

    base = os.environ.get("GRANUCOH_CACHE_DIR")
    if base:
        root = Path(base)
    else:
        root = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "granucoh"
    try:
        version = metadata.version("granucoh")
    except metadata.PackageNotFoundError:  # run from a source tree
        version = "source"
    import numba

    folder = root / f"kernels-{version}-numba{numba.__version__}-{_shared_hash()}"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@functools.lru_cache(maxsize=None)
def _shared_hash() -> str:
    """A hash of the compiled code every kernel imports (``jit/shared.py`` and
    ``model/constraints.py``): numba's cache of a kernel does not see a change to a function
    it calls, so a change there (a source tree, an editable install) takes a new folder."""
    from ..model import constraints
    from . import shared

    digest = hashlib.sha256()
    for module in (shared, constraints):
        digest.update(Path(module.__file__).read_bytes())
    return digest.hexdigest()[:12]


def load(source: str):
    """The module of a generated kernel's ``source`` (written to the cache if new)."""
    name = "granucoh_kernel_" + hashlib.sha256(source.encode()).hexdigest()[:24]
    with _LOCK:
        if name in _MODULES:
            return _MODULES[name]
        path = directory() / f"{name}.py"
        if not path.exists():
            partial = path.with_suffix(f".{os.getpid()}-{secrets.token_hex(4)}.tmp")
            partial.write_text(source)
            try:  # written once: another process may be writing the same file, and
                os.link(partial, path)  # a rewrite's new time stamp would void numba's cache
            except FileExistsError:
                pass
            finally:
                partial.unlink()
        spec = importlib.util.spec_from_file_location(name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
        module.READY = path.with_suffix(".ready")
        _MODULES[name] = module
        return module


def _timings() -> Path:
    return directory() / "compile_seconds.json"


def _estimate() -> float:
    try:
        return float(json.loads(_timings().read_text())["last"])
    except (OSError, ValueError, KeyError, TypeError):
        return COMPILE_GUESS


def compile_in_the_open(module, compile_now, what: str) -> None:
    """Run ``compile_now()`` (the first call of the kernel, which compiles it or loads it
    from numba's cache) in a thread; the first time for this kernel file, say so on standard
    error. Ctrl-C in the main thread interrupts the wait (KeyboardInterrupt)."""
    if module.READY.exists():
        compile_now()
        return
    estimate = _estimate()
    stream = sys.stderr
    tty = getattr(stream, "isatty", lambda: False)()
    print(f"granucoh: compiling the fast path for {what} (once per install, about "
          f"{estimate:.0f} s; Ctrl-C to stop)", file=stream, flush=True)
    failure: list = []

    def work():
        try:
            compile_now()
        except BaseException as exc:  # noqa: BLE001 - handed to the main thread
            failure.append(exc)

    start = time.perf_counter()
    worker = threading.Thread(target=work, name="granucoh-compile", daemon=True)
    worker.start()
    shown = 0
    while worker.is_alive():
        worker.join(0.25)
        elapsed = time.perf_counter() - start
        if tty and int(elapsed) >= shown + 5:
            shown = int(elapsed)
            print(f"\rgranucoh: compiling ... {shown} s", end="", file=stream, flush=True)
    if tty and shown:
        print(file=stream)
    if failure:
        raise failure[0]
    elapsed = time.perf_counter() - start
    try:
        _timings().write_text(json.dumps({"last": elapsed}))
        module.READY.write_text(f"{elapsed:.3f}\n")
    except OSError:  # a read-only cache still works; the message just repeats
        pass
