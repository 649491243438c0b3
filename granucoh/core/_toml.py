"""Reading the TOML of scene and fraction files: one way for both, every failure a
ValueError that names the file.

``tomllib`` parses nested arrays and inline tables by recursion, so a file of 50,000
nested brackets overflows Python's stack; :func:`nesting` measures the depth first,
outside strings and comments, and a file nested deeper than :data:`MAX_DEPTH` is refused
before it is parsed.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

__all__ = ["read_text", "parse", "nesting", "MAX_DEPTH", "MAX_BYTES"]

#: The deepest nesting of arrays and inline tables read (a scene file needs 2 or 3).
MAX_DEPTH = 32
#: The largest file read (bytes): a scene file is a few lines.
MAX_BYTES = 1_000_000

#: TOML's strings (multi-line first) and comments, which may hold any bracket.
_OPAQUE = re.compile(r'"""[\s\S]*?"""|\'\'\'[\s\S]*?\'\'\'|"(?:\\.|[^"\\\n])*"|\'[^\'\n]*\'|#[^\n]*')
_BRACKETS = re.compile(r"[\[\]{}]")


def nesting(text: str) -> int:
    """The deepest nesting of brackets and braces in ``text`` outside strings and comments
    (a table header ``[a]`` counts 1)."""
    depth = deepest = 0
    for match in _BRACKETS.finditer(_OPAQUE.sub("", text)):
        depth += 1 if match.group() in "[{" else -1
        deepest = max(deepest, depth)
    return deepest


def parse(text: str, source: str) -> dict:
    """The TOML document ``text`` (from ``source``, named in every error)."""
    depth = nesting(text)
    if depth > MAX_DEPTH:
        raise ValueError(f"{source}: arrays or inline tables nested {depth} deep, more than "
                         f"{MAX_DEPTH}; a scene file nests 2 or 3 deep")
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"{source}: not valid TOML: {exc}") from None
    except RecursionError:  # nesting() bounds the depth; this is the last guard
        raise ValueError(f"{source}: nested too deep to read") from None


def read_text(path, what: str = "scene file") -> str:
    """The UTF-8 text of the file at ``path``, refused (naming it) if it is not a regular
    file of at most :data:`MAX_BYTES` bytes, cannot be read or is not UTF-8."""
    p = Path(path)
    name = repr(str(p)[:200])
    if not p.is_file() or p.stat().st_size > MAX_BYTES:
        raise ValueError(f"{what} {name} is not a regular file of at most {MAX_BYTES:,} "
                         "bytes" if p.exists() else f"{what} {name} cannot be read: it does "
                         "not exist")
    try:
        return p.read_bytes().decode("utf-8")
    except OSError as exc:
        raise ValueError(f"{what} {name} cannot be read: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise ValueError(f"{what} {name} is not UTF-8 text (byte {exc.start}: "
                         f"{exc.object[exc.start:exc.start + 1]!r}); save it as UTF-8") from None
