"""The pluggy markers of granucoh's entry-point group (re-exported by :mod:`granucoh.plugins`,
where plugin authors take them): defined here, below the laws, so that the built-in laws'
registration module needs nothing above them."""

import pluggy

PROJECT = "granucoh"
hookspec = pluggy.HookspecMarker(PROJECT)
hookimpl = pluggy.HookimplMarker(PROJECT)
