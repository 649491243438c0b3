"""Cross-check decks (granucoh.outputs.export): what they say, and what the real programs answer.

The text tests always run. The run tests take the deck to the real LIGGGHTS or
LAMMPS (Debian packages ``liggghts`` and ``lammps``; ``.ci/run`` installs them)
and skip, with the reason, where the program is missing: at granucoh's own
escape velocity at the deck's time step, the program must keep the API 1 %
below it and lose it 1 % above it.
"""

import re
import shutil
import subprocess
import sys

import pytest

from granucoh.api import make_scene
from granucoh.outputs.export import (MARK, deck_text, escape_at_deck_step, program_detaches,
                                     program_escape_velocity, read_outcome)


def _scene(law, conventions="paper", **kw):
    return make_scene(scene="wall", law=law, bond=kw.pop("bond", 500.0), conventions=conventions,
                      **kw)


def _value(text, keyword):
    """The numbers after ``keyword`` on its line of the deck."""
    line = next(ln for ln in text.splitlines() if keyword in ln)
    return [float(x) for x in line.split(keyword, 1)[1].split() if re.fullmatch(r"[-+.\deE]+", x)]


def test_liggghts_sjkr_conversions():
    """The paper's area pi R* delta is LIGGGHTS sjkr2 with k / 4 exactly; the lens area is
    LIGGGHTS sjkr with k itself (granucoh.core.converters)."""
    paper = _scene("sjkr")
    text, info = deck_text(paper, "liggghts", 5e-7)
    assert "cohesion sjkr2" in text
    k = paper.cohesion.cohesion_energy_density
    assert _value(text, "cohesionEnergyDensity peratomtypepair 3") == pytest.approx([k / 4] * 9)
    lens = _scene("sjkr", "liggghts")
    text, _ = deck_text(lens, "liggghts", 5e-7)
    assert "cohesion sjkr " in text
    assert _value(text, "cohesionEnergyDensity peratomtypepair 3")[0] == pytest.approx(
        lens.cohesion.cohesion_energy_density)
    assert info["steps"] > 0 and info["break_distance"] == pytest.approx(105e-6)


def test_liggghts_materials_per_type_and_pair():
    """Per-body materials go to the atom types (1 API, 2 carrier, 3 wall), per-pair
    coefficients to the type-pair matrix, symmetric."""
    sc = _scene("sjkr", materials={"wall": {"youngs_modulus": 7e6}},
                pairs={"carrier_wall": {"static_friction": 0.3}}, rolling="none")
    text, _ = deck_text(sc, "liggghts", 5e-7)
    assert _value(text, "youngsModulus peratomtype") == [5e6, 5e6, 7e6]
    mu = _value(text, "coefficientFriction peratomtypepair 3")
    assert mu[1 * 3 + 2] == mu[2 * 3 + 1] == 0.3 and mu[0 * 3 + 1] == 0.45
    assert "rolling_friction" not in text and "coefficientRollingFriction" not in text


def test_lammps_deck_conversions():
    sc = _scene("jkr", "lammps", rolling="none")
    text, info = deck_text(sc, "lammps", 5e-7)
    assert info["exact"] and not info["notes"]
    assert _value(text, "jkr")[3] == pytest.approx(sc.cohesion.surface_energy)
    e, nu = 5e6, 0.2
    assert _value(text, "hertz/material")[0] == pytest.approx(e / (1 + nu))  # module notes
    assert "rolling" not in text.split("pair_style")[1].split("fix integrate")[0]
    text, info = deck_text(_scene("jkr"), "lammps", 5e-7)  # paper: point C and CDT
    assert " rolling sds " in text and len(info["notes"]) == 2


@pytest.mark.parametrize("code, kwargs, words", [
    ("liggghts", {"law": "jkr"}, "no 'jkr' cohesion"),
    ("lammps", {"law": "sjkr"}, "no 'sjkr' cohesion"),
    ("lammps", {"law": "jkr", "materials": {"wall": {"youngs_modulus": 7e6}}}, "one material"),
    ("lammps", {"law": "jkr", "restitution": 0.5}, "no damping"),
    ("liggghts", {"law": "sjkr", "materials": {"wall": {"youngs_modulus": float("inf")}}},
     "rigid wall"),
    ("fortran", {"law": "sjkr"}, "code must be one of"),
])
def test_refused_with_the_reason(code, kwargs, words):
    law = kwargs.pop("law")
    with pytest.raises(ValueError, match=words):
        deck_text(_scene(law, **kwargs), code, 5e-7)


def test_refuses_other_scenes_and_bad_dt():
    with pytest.raises(ValueError, match="cannot be written as a deck"):
        deck_text(make_scene(scene="impulsive", law="sjkr", bond=500), "liggghts", 5e-7)
    with pytest.raises(ValueError, match="dt must be"):
        deck_text(_scene("sjkr"), "liggghts", float("nan"))


def test_read_outcome():
    assert read_outcome(f"x\n{MARK} 1\n") and not read_outcome(f"{MARK} 0\nbye\n")
    with pytest.raises(ValueError, match="did not finish"):
        read_outcome("ERROR: something\n")


def test_cli_export_writes_the_deck_and_granucoh_answer(tmp_path):
    out = subprocess.run([sys.executable, "-m", "granucoh", "export", "--code", "liggghts",
                          "--law", "sjkr", "--bond", "500", "--v0", "0.2", "--out",
                          str(tmp_path / "d"), "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    import json

    result = json.loads(out.stdout)
    assert (tmp_path / "d" / "in.liggghts").read_text().rstrip().endswith(f'{MARK} ${{verdict}}"')
    assert result["granucoh_detached"] is True  # 0.2 m/s is above v_e = 0.153 m/s
    bad = subprocess.run([sys.executable, "-m", "granucoh", "export", "--code", "lammps",
                          "--law", "sjkr", "--bond", "500", "--v0", "0.2", "--out",
                          str(tmp_path / "e")], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "jkr" in bad.stderr


def _needs(code):
    program = {"liggghts": "liggghts", "lammps": "lmp"}[code]
    return pytest.mark.skipif(shutil.which(program) is None,
                              reason=f"{program} not installed: apt-get install {code}")


CASES = [
    pytest.param("liggghts", dict(law="sjkr", conventions="liggghts"), marks=_needs("liggghts"),
                 id="liggghts-sjkr-lens"),
    pytest.param("liggghts", dict(law="sjkr", bond=5000.0), marks=_needs("liggghts"),
                 id="liggghts-sjkr2-paper-Bo5000"),
    pytest.param("liggghts", dict(law="sjkr", theta_deg=10.0, conventions="liggghts"),
                 marks=_needs("liggghts"), id="liggghts-theta10"),
    pytest.param("liggghts", dict(law="sjkr", restitution=0.5,
                                  conventions="liggghts",
                                  materials={"carrier": {"youngs_modulus": 1e7}},
                                  pairs={"carrier_wall": {"static_friction": 0.3}}),
                 marks=_needs("liggghts"), id="liggghts-damped-materials"),
    pytest.param("lammps", dict(law="jkr", conventions="lammps", rolling="none"),
                 marks=_needs("lammps"), id="lammps-jkr"),
    pytest.param("lammps", dict(law="jkr", conventions="lammps", friction=0.0, bond=5000.0,
                                rolling="none"), marks=_needs("lammps"), id="lammps-jkr-mu0"),
    pytest.param("lammps", dict(law="jkr", conventions="lammps"), marks=_needs("lammps"),
                 id="lammps-jkr-cdt-as-sds"),
]


@pytest.mark.parametrize("code, kwargs", CASES)
def test_real_program_agrees_on_both_sides(code, kwargs):
    scene = _scene(kwargs.pop("law"), kwargs.pop("conventions", "paper"), **kwargs)
    v, dt = escape_at_deck_step(scene, code)
    assert not program_detaches(scene, code, 0.99 * v, dt)
    assert program_detaches(scene, code, 1.01 * v, dt)


@_needs("lammps")
def test_lammps_tells_the_paper_break_apart():
    """The paper breaks JKR at point C, not at the force minimum: its escape velocity is
    0.8 % higher, and LAMMPS already loses the API 0.4 % below it."""
    scene = _scene("jkr", "lammps", rolling="none")
    paper = _scene("jkr", rolling="none")
    v, dt = escape_at_deck_step(paper, "lammps")
    assert program_detaches(scene, "lammps", 0.996 * v, dt)


@_needs("liggghts")
def test_the_real_programs_escape_velocity_by_bisection():
    """program_escape_velocity (the validation figure's): LIGGGHTS' own escape velocity of the
    paper's set-up at granucoh's step, bisected to 1e-4, brackets granucoh's to 0.03 %
    (measured: 0.001 %); a bracket that does not hold is reported, not searched."""
    scene = _scene("sjkr")
    ours, dt = escape_at_deck_step(scene, "liggghts")
    low, high = program_escape_velocity(scene, "liggghts", 0.99 * ours, 1.01 * ours, dt,
                                        rel=1e-4)
    assert high - low <= 1e-4 * high
    assert low < ours * (1 + 3e-4) and high > ours * (1 - 3e-4)
    with pytest.raises(RuntimeError, match="does not hold"):
        program_escape_velocity(scene, "liggghts", 1.01 * ours, 1.02 * ours, dt)
