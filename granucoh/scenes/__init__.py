"""Scenes: one module each, registered by name.

A scene module defines ``NAME`` (str), ``SUMMARY`` (one line),
``validate(scene)`` (raise ``ValueError`` naming the parameter for a
:class:`~granucoh.scene.Scene` this scene cannot run) and
``build(scene) -> Model`` (:class:`~granucoh.scenes.base.Model`: system,
initial state, stop rule, scales); optionally ``deck_start(scene)``, where
the bodies start in another code's input script (:mod:`granucoh.outputs.export`; the
wall scene has it). The built-in ones (``wall``,
``impulsive``, ``slide``, ``oblique``, ``spin``, ``spin_steady``, ``sphere``, ``head_on``, ``coated``, and ``bodies``, the general scene of bodies, contacts and a stop
rule given as data) come in through the same ``granucoh`` entry point
as the built-in laws; a plugin returns its scene modules from the hook
``granucoh_register_scenes``, and :func:`register` adds one at run time.
"""

from __future__ import annotations

from types import ModuleType
from typing import Any

from .base import Model, Scales, StopRule

__all__ = ["Model", "Scales", "StopRule", "register", "get", "names", "searched", "BUILTIN",
           "check_builder"]

BUILTIN = ("wall", "impulsive", "slide", "oblique", "spin", "spin_steady", "sphere",
           "head_on", "coated", "bodies")
_EXTRA: dict[str, Any] = {}


def check_builder(builder: Any) -> str | None:
    """Why ``builder`` is not a usable scene module, or None if it is."""
    name = getattr(builder, "NAME", None)
    if not isinstance(name, str) or not name.isidentifier():
        return f"scene {builder!r} has NAME {name!r}; expected an identifier"
    for attr in ("validate", "build"):
        if not callable(getattr(builder, attr, None)):
            return f"scene {name!r} has no callable {attr}()"
    return None


def register(builder: ModuleType | Any, replace: bool = False) -> None:
    """Add a scene module at run time (tests, notebooks); a plugin uses the hook instead."""
    why = check_builder(builder)
    if why:
        raise ValueError(why)
    if not replace and builder.NAME in _all():
        raise ValueError(f"scene {builder.NAME!r} is already registered; pass replace=True")
    _EXTRA[builder.NAME] = builder


def _all() -> dict[str, Any]:
    from ..plugins import registry

    return {**registry().scenes, **_EXTRA}


def get(name: str):
    """The scene module registered as ``name``."""
    found = _all()
    if name not in found:
        raise ValueError(f"kind must be one of {', '.join(map(repr, sorted(found)))}, "
                         f"got {name!r}")
    return found[name]


def names() -> list[str]:
    return sorted(_all())


def searched(scene) -> dict | None:
    """What a scene's search finds when it is not the escape velocity of an impact speed
    (its module's SEARCHED: name, symbol, key, unit and the words of its event; the spin
    scenes' spin rate, the sphere scene's sticking velocity), or None. ``scene``: a scene's
    name, or a :class:`~granucoh.scene.Scene`, whose module may say it per scene
    (``searched_words(scene)``: the bodies scene's, from its stop rule)."""
    if isinstance(scene, str):
        return getattr(get(scene), "SEARCHED", None)
    module = scene.builder()
    words = getattr(module, "searched_words", None)
    return words(scene) if words is not None else getattr(module, "SEARCHED", None)
