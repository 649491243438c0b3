"""The ``granucoh`` command's entry point: the command line (:mod:`granucoh.cli`) imported
here, so that Ctrl-C while it loads is one line and status 130, as at any later moment
(:func:`granucoh.cli.main`) and while the package itself loads (``granucoh/__init__.py``)."""

import sys


def main() -> int:
    try:
        from .cli import main as command_line
    except KeyboardInterrupt:
        sys.stderr.write("granucoh: interrupted\n")
        return 130
    return command_line()
