"""The steady spin scene: the spin scene with the API starting where the bond holds the
co-rotation (quasi-static, the limit of a slow spin-up); see :mod:`granucoh.scenes.spin`."""

from __future__ import annotations

from . import spin

NAME = "spin_steady"
SUMMARY = ("a free carrier spinning at omega = v0 (rad/s), the API co-rotating at the "
           "overlap that holds it (quasi-static)")
SEARCHED = spin.SEARCHED
START = "steady"
validate = spin.validate


def build(scene):
    return spin.build(scene, START)


def default_bracket(scene):
    return spin.default_bracket(scene, START)
