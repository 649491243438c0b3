"""Cross-check decks: the wall scene as an input script of LIGGGHTS or LAMMPS.

:func:`export_deck` writes the scene at one impact speed in the other code's
own syntax, every parameter converted to that code's meaning
(:mod:`granucoh.core.converters`, :mod:`granucoh.core.conventions`), at granucoh's time
step, and says what granucoh itself gives at that speed and step. Run the deck
with the real program (``liggghts -in in.liggghts``, ``lmp -in in.lammps``);
its last line reads ``granucoh-check: detached 1`` or ``... 0``, the same test
as granucoh's stop rule (the API–carrier distance ever beyond the break
distance: a final-state test would be fooled by an API that bounces off the wall
and sticks again). :func:`run_deck` does that and parses the answer.

What each code can express, and so what the deck refuses or only approximates
(docs/laws.md's table has the same):

LIGGGHTS 3.8 (``pair_style gran``, ``fix wall/gran``)
    Hertz with restitution damping, Mindlin ``tangential history``, ``cohesion
    sjkr`` / ``sjkr2``, ``rolling_friction cdt``; one material per atom type
    and coefficients per type pair, so per-body materials and per-pair
    coefficients are exact. No JKR or VDW (refused). Its CDT takes the elastic
    force k_n delta (granucoh's ``rolling_force="elastic"``) and its Coulomb cap
    the contact force without cohesion (``cap_force="contact"``): with damping
    (e < 1) under other conventions the deck differs by the damping part (a
    note says so; ``--conventions liggghts`` is exact). Its CDT is the bare law
    (granucoh ``cdt="bare"``; the stick treatment differs by its regularisation).
LAMMPS (``pair_style granular``, ``fix wall/gran granular``)
    ``jkr`` normal model (DMT and Hertz exist too, not SJKR or VDW: refused),
    Mindlin tangential spring, no rolling resistance or ``rolling sds``, a
    spring–dashpot–slider whose sliding limit is CDT's torque: the deck writes it
    stiff (k_roll = k_t at the equilibrium overlap) and notes it as an
    approximation. JKR breaks at the force minimum only (``jkr_break=
    "pull_off_force"``; the paper's point C is noted as a difference). One
    material for every body (the 2021 ``fix wall/gran`` mixes moduli its own
    way, corrected below for one material), no damping (LAMMPS 2021 has no
    restitution-based damping of this form: e < 1 refused).

Both: the wall scene only (a normal impact, gravity as chosen), a finite wall
modulus (a rigid wall E = inf is refused).

Two things of the LAMMPS version Debian ships (29 Sep 2021) are corrected in
its deck, both measured, not assumed (``benchmarks/lammps_jkr.py``): ``fix
wall/gran`` mixes the wall modulus as E / (2 (1 - nu)) instead of
E / (2 (1 - nu^2)), so the deck passes E / (1 + nu) for the wall; ``tangential
mindlin NULL`` on the wall is not 8 G*, so k_t = 8 G* is given explicitly.
"""

from __future__ import annotations

import math
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from ..core.converters import jkr_to_lammps, sjkr_to_liggghts

__all__ = ["CODES", "PROGRAMS", "export_deck", "deck_text", "run_deck", "read_outcome",
           "run_steps", "deck_stepper", "escape_at_deck_step", "program_detaches",
           "program_escape_velocity"]

#: The codes a deck can be written for, and the program that runs each.
CODES = ("liggghts", "lammps")
PROGRAMS = {"liggghts": "liggghts", "lammps": "lmp"}
MARK = "granucoh-check: detached"


def run_steps(scene, v0: float, dt: float) -> int:
    """Steps of the deck's run at v0 (the scene module's ``deck_start`` duration)."""
    return math.ceil(_layout(attrs.evolve(scene, v0=v0))["duration"] / dt)


def _layout(scene) -> dict:
    from .. import scenes

    start = getattr(scenes.get(scene.kind), "deck_start", None)
    if start is None:
        raise ValueError(f"scene {scene.kind!r} cannot be written as a deck: its module has no "
                         "deck_start (the wall scene has)")
    return start(scene)


def _scalar(scene) -> None:
    for name in ("v0", "theta"):
        if np.ndim(getattr(scene, name)) != 0:
            raise ValueError(f"a deck is one run: {name} must be one value")


def _check(scene, code: str) -> list[str]:
    """Refuse what the code cannot express; return the notes on what it only approximates."""
    if code not in CODES:
        raise ValueError(f"code must be one of {', '.join(CODES)}, got {code!r}")
    _scalar(scene)
    _layout(scene)
    if scene.contact.name != "hertz_mindlin":
        raise ValueError(f"{code} decks use Hertz–Mindlin contact, got {scene.contact.name!r}")
    if not math.isfinite(scene.wall.material.youngs_modulus):
        raise ValueError("a rigid wall (youngs_modulus = inf) cannot be written for "
                         f"{code}: give the wall a finite modulus")
    if scene.wall_cohesion:
        raise ValueError("wall_cohesion is not written to decks (the wall has no cohesion)")
    notes: list[str] = []
    law, rolling = scene.cohesion.name, scene.rolling.name
    pairs = (scene.api_carrier_pair(), scene.carrier_wall_pair(), scene.api_wall_pair())
    if code == "liggghts":
        if law != "sjkr":
            raise ValueError(f"LIGGGHTS 3.8 has no {law!r} cohesion: export sjkr to LIGGGHTS, "
                             "jkr to LAMMPS")
        if rolling not in ("cdt", "none"):
            raise ValueError(f"LIGGGHTS has no rolling law {rolling!r} (cdt or none)")
        damped = any(p.restitution < 1.0 for p in pairs)
        conv = scene.conventions
        if damped and (conv.rolling_force != "elastic" or conv.cap_force != "contact"):
            notes.append("with damping (e < 1) LIGGGHTS's CDT torque and Coulomb cap leave the "
                         "damping force out; this scene's conventions keep it in, so the deck "
                         "differs by that part (--conventions liggghts is exact)")
        if rolling == "cdt":
            notes.append("LIGGGHTS's CDT is the bare law (granucoh cdt='bare'); granucoh's "
                         "default stick treatment differs by its regularisation")
        return notes
    if law != "jkr":
        raise ValueError(f"LAMMPS pair granular has no {law!r} cohesion: export jkr to LAMMPS, "
                         "sjkr to LIGGGHTS")
    mats = {scene.api.material, scene.carrier.material, scene.wall.material}
    if len(mats) != 1:
        raise ValueError("a LAMMPS deck takes one material for API, carrier and wall (the "
                         "2021 fix wall/gran mixes moduli its own way)")
    if any(p.restitution != 1.0 for p in pairs):
        raise ValueError("a LAMMPS deck has no damping: restitution must be 1")
    coeffs = {(p.static_friction, p.rolling_friction) for p in pairs}
    if len(coeffs) != 1:
        raise ValueError("a LAMMPS deck takes one friction and rolling friction for every "
                         "contact")
    if rolling not in ("cdt", "none"):
        raise ValueError(f"LAMMPS has no rolling law {rolling!r} (cdt, written as rolling sds, "
                         "or none)")
    if rolling == "cdt":
        notes.append("LAMMPS has no CDT: the deck writes rolling sds, a stiff spring-dashpot-"
                     "slider whose sliding torque is CDT's (approximate; --rolling none is "
                     "exact)")
    if not jkr_to_lammps(scene.cohesion)[1]:
        notes.append("LAMMPS breaks JKR at the force minimum; this scene breaks at point C "
                     "(--conventions lammps or --law-option break_at=pull_off_force is exact)")
    return notes


def _break_distance(scene) -> float:
    pair = scene.api_carrier_pair()
    return scene.api.radius + scene.carrier.radius - float(scene.cohesion.break_overlap(pair))


def _g(x) -> str:
    return f"{float(x):.17g}"


_COMMON_TAIL = """\
timestep {dt}
variable r equal sqrt((x[2]-x[1])^2+(y[2]-y[1])^2+(z[2]-z[1])^2)
variable beyond equal v_r>{r_break}
# the running mean of "beyond the break distance" is > 0 iff the API ever left
fix detached all ave/time 1 1 1 v_beyond ave running
{halt}thermo_style custom step v_r
thermo {thermo}
run {steps}
variable verdict equal f_detached>0
print "{mark} ${{verdict}}"
"""

_LIGGGHTS = """\
# granucoh {version}: the wall scene for LIGGGHTS 3.8 (written by granucoh export)
{header}atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block {box} units box
create_box 3 box
neighbor {skin} bin
neigh_modify delay 0
# types: 1 API, 2 carrier, 3 wall
fix m1 all property/global youngsModulus peratomtype {E}
fix m2 all property/global poissonsRatio peratomtype {nu}
fix m3 all property/global coefficientRestitution peratomtypepair 3 {e}
fix m4 all property/global coefficientFriction peratomtypepair 3 {mu}
{rolling_coeff}{cohesion_coeff}pair_style gran model hertz tangential history {cohesion}{rolling}
pair_coeff * *
fix wall all wall/gran model hertz tangential history{rolling} primitive type 3 zplane 0.0
create_atoms 2 single {carrier}
create_atoms 1 single {api}
set atom 1 diameter {dc} density {rho_c}
set atom 2 diameter {da} density {rho_a}
velocity all set {velocity}
{gravity}fix integrate all nve/sphere
"""

_LAMMPS = """\
# granucoh {version}: the wall scene for LAMMPS (written by granucoh export)
{header}units si
atom_style sphere
atom_modify map array
boundary f f f
region box block {box}
create_box 1 box
create_atoms 1 single {carrier}
create_atoms 1 single {api}
set atom 1 diameter {dc} density {rho}
set atom 2 diameter {da} density {rho}
velocity all set {velocity}
pair_style granular
pair_coeff * * jkr {E} 0.0 {nu} {gamma} tangential mindlin {kt} 0.0 {mu}{rolling}
fix integrate all nve/sphere
fix wall all wall/gran granular hertz/material {E_wall} 0.0 {nu} &
    tangential mindlin {kt} 0.0 {mu}{rolling} zplane 0.0 NULL
{gravity}comm_modify vel yes
neighbor {skin} bin
neigh_modify delay 0 every 1 check yes
"""


def _matrix(values) -> str:
    return " ".join(_g(x) for row in values for x in row)


def _liggghts(scene) -> dict:
    bodies = (scene.api.material, scene.carrier.material, scene.wall.material)
    pairs = {(0, 1): scene.api_carrier_pair(), (1, 2): scene.carrier_wall_pair(),
             (0, 2): scene.api_wall_pair()}

    def table(name):  # the type-pair matrix: the pair's value, else the material's own
        return [[getattr(pairs.get((min(i, j), max(i, j))), name, None)
                 if (min(i, j), max(i, j)) in pairs else getattr(bodies[i], name)
                 for j in range(3)] for i in range(3)]

    # LIGGGHTS sjkr: k_L times the lens area = granucoh area="lens" exactly; sjkr2:
    # k_L 2 pi delta (2 R*) = the paper's k pi R* delta (Eq. 10) with k_L = k / 4
    model, k_l = sjkr_to_liggghts(scene.cohesion)
    rolling = scene.rolling.name == "cdt"
    return {
        "E": " ".join(_g(m.youngs_modulus) for m in bodies),
        "nu": " ".join(_g(m.poisson_ratio) for m in bodies),
        "e": _matrix(table("restitution")), "mu": _matrix(table("static_friction")),
        "rolling_coeff": (f"fix m5 all property/global coefficientRollingFriction "
                          f"peratomtypepair 3 {_matrix(table('rolling_friction'))}\n"
                          if rolling else ""),
        "cohesion_coeff": ("fix m6 all property/global cohesionEnergyDensity peratomtypepair 3 "
                           + " ".join([_g(k_l)] * 9) + "\n"),
        "cohesion": "cohesion " + model,
        "rolling": " rolling_friction cdt" if rolling else "",
        "rho_a": _g(scene.api.material.density), "rho_c": _g(scene.carrier.material.density),
        "converted": {"cohesionEnergyDensity": k_l, "cohesion": model},
    }


def _lammps(scene) -> dict:
    mat = scene.api.material
    e, nu = mat.youngs_modulus, mat.poisson_ratio
    g_star = e / (4.0 * (2.0 - nu) * (1.0 + nu))  # G* of two equal materials (Mindlin)
    pair = scene.api_carrier_pair()
    kt = 8.0 * g_star  # LAMMPS mindlin k_t is per unit contact radius: 8 G* a
    rolling = ""
    if scene.rolling.name == "cdt":
        # sds: stiff spring (k_t a at the equilibrium overlap), no damping, slider mu_r
        a = math.sqrt(pair.effective_radius
                      * float(scene.cohesion.equilibrium_overlap(pair)))
        rolling = f" rolling sds {_g(kt * a)} 0.0 {_g(pair.rolling_friction)}"
    gamma, _ = jkr_to_lammps(scene.cohesion)  # exact or noted by _check (the break point)
    return {"E": _g(e), "nu": _g(nu), "gamma": _g(gamma), "kt": _g(kt),
            "mu": _g(pair.static_friction), "rolling": rolling,
            # the 2021 fix wall/gran mixes E / (2 (1 - nu)): pass E / (1 + nu) (module notes)
            "E_wall": _g(e / (1.0 + nu)), "rho": _g(mat.density),
            "converted": {"surface_energy": gamma,
                          "mindlin_kt": kt, "wall_modulus_passed": e / (1.0 + nu)}}


def deck_text(scene, code: str, dt: float, steps: int | None = None,
              thermo: int = 1) -> tuple[str, dict]:
    """The input script of ``scene`` (one run at ``scene.v0``) for ``code`` at step ``dt``,
    and a dict of what was converted and noted."""
    from .. import version

    notes = _check(scene, code)
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise ValueError(f"dt must be a time step in s (> 0), got {dt!r}")
    start = _layout(scene)
    steps = math.ceil(start["duration"] / dt) if steps is None else int(steps)
    rc, ra = scene.carrier.radius, scene.api.radius
    r_break = _break_distance(scene)
    span = 4.0 * rc + 4.0 * ra
    common = {
        "version": version(),
        "header": "".join(f"# note: {n}\n" for n in notes),
        "box": f"{_g(-span)} {_g(span)} {_g(-span)} {_g(span)} {_g(-0.2 * rc)} {_g(span * 4)}",
        "skin": _g(0.02 * rc), "carrier": " ".join(map(_g, start["carrier"])),
        "api": " ".join(map(_g, start["api"])), "dc": _g(2 * rc), "da": _g(2 * ra),
        "velocity": " ".join(map(_g, start["velocity"])),
        "gravity": (f"fix gravity all gravity {_g(scene.gravity_value)} vector 0 0 -1\n"
                    if scene.gravity else ""),
    }
    own = _liggghts(scene) if code == "liggghts" else _lammps(scene)
    converted = own.pop("converted")
    body = (_LIGGGHTS if code == "liggghts" else _LAMMPS).format(**common, **own)
    halt = (f"fix stop all halt 1 v_r > {_g(r_break * (1 + 1e-12))} error continue\n"
            if code == "lammps" else "")
    body += _COMMON_TAIL.format(dt=_g(dt), r_break=_g(r_break), halt=halt, thermo=thermo,
                                steps=steps, mark=MARK)
    return body, {"code": code, "dt": dt, "steps": steps, "break_distance": r_break,
                  "converted": converted, "notes": notes, "exact": not notes}


def read_outcome(stdout: str) -> bool:
    """The deck's verdict from the program's output: did the API detach?"""
    for line in reversed(stdout.splitlines()):
        if line.startswith(MARK):
            return line.split()[-1] == "1"
    raise ValueError(f"no '{MARK} ...' line in the program's output: the run did not finish")


def run_deck(path, code: str, timeout: float = 600.0) -> bool:
    """Run the deck at ``path`` with the real program; did the API detach?"""
    program = shutil.which(PROGRAMS[code])
    if program is None:
        raise FileNotFoundError(f"{PROGRAMS[code]} not found (Debian package {code})")
    path = Path(path)
    args = [program, "-in", path.name, "-log", "none"] + (["-nocite"] if code == "lammps" else [])
    try:
        done = subprocess.run(args, capture_output=True, text=True, cwd=path.parent,
                              timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        raise RuntimeError(f"{code} did not finish within {timeout:g} s") from None
    if done.returncode != 0:
        tail = (done.stdout + done.stderr).strip().splitlines()[-3:]
        raise RuntimeError(f"{code} failed (status {done.returncode}): " + " | ".join(tail))
    return read_outcome(done.stdout)


def deck_stepper(code: str, **options):
    """granucoh's fixed step beside ``code``'s deck: ``cdt="bare"`` for LIGGGHTS, whose CDT
    is the bare law; ``options`` as FixedStep's."""
    from ..integrators import FixedStep

    return FixedStep(cdt="bare" if code == "liggghts" else "stick", **options)


def escape_at_deck_step(scene, code: str, accuracy: float = 1e-4) -> tuple[float, float]:
    """(granucoh's escape velocity of the wall ``scene`` in m/s, the step in s) at the fixed
    step a deck for ``code`` runs at: the auto step planned at 0.3 m/s, near these escape
    velocities (at the scene's default v0 = 1 m/s it would be finer than these searches
    need), searched to ``accuracy`` without refinement."""
    from ..studies.escape import find_escape_velocity

    stepper = deck_stepper(code).resolved(attrs.evolve(scene, v0=0.3).model())
    res = find_escape_velocity(scene, integrator=stepper, estimate=False, accuracy=accuracy)
    return float(res.escape_velocity), float(stepper.dt)


def export_deck(scene, code: str, out, dt: float | None = None, run: bool = False,
                kernel: str = "auto") -> dict[str, Any]:
    """Write ``out/in.<code>`` for ``scene`` at its ``v0``, with granucoh's answer beside it.

    ``dt`` (s): the time step of both sides (default granucoh's ``dt="auto"`` for the
    scene). granucoh runs the same scene at that fixed step (``cdt="bare"`` for LIGGGHTS,
    whose CDT is the bare law; ``kernel`` where that run goes); ``run=True`` also runs the
    real program and reports its verdict. Returns the files, settings, conversions, notes and
    verdicts.
    """
    _check(scene, code)
    model = scene.model()
    # a cross-check at an unstable step means nothing: refused, not warned
    stepper = deck_stepper(code, on_unstable="raise", kernel=kernel,
                           **({} if dt is None else {"dt": dt}))
    dt_used = float(stepper.resolved(model).dt)
    text, info = deck_text(scene, code, dt_used)
    ours = stepper.resolved(model).run(model)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"in.{code}"
    path.write_text(text)
    result = {**info, "deck": str(path), "program": PROGRAMS[code], "v0": float(scene.v0),
              "granucoh_detached": bool(np.asarray(ours.detached)),
              "granucoh_settings": {**stepper.settings(), "dt": dt_used,
                                    "kernel": ours.integrator["kernel"]}}
    if run:
        theirs = run_deck(path, code)
        result.update({f"{code}_detached": theirs,
                       "agree": theirs == result["granucoh_detached"]})
    return result


def program_escape_velocity(scene, code: str, low: float, high: float, dt: float,
                            rel: float = 2e-5) -> tuple[float, float]:
    """The real program's escape velocity of ``scene`` (m/s) at the time step ``dt``, by
    bisection of its verdicts on decks at speeds between ``low`` (it keeps the API) and
    ``high`` (it loses it) until the bracket is ``rel`` of its top: the last (low, high).
    A bracket that does not hold is reported, not searched."""
    if program_detaches(scene, code, low, dt) or not program_detaches(scene, code, high, dt):
        raise RuntimeError(f"{PROGRAMS[code]}: the bracket [{low:g}, {high:g}] m/s does "
                           "not hold (it should keep the API at the low end and lose it at "
                           "the high end)")
    while high - low > rel * high:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if program_detaches(scene, code, mid, dt) else (mid, high)
    return low, high


def program_detaches(scene, code: str, v0: float, dt: float) -> bool:
    """The real program's verdict on ``scene``'s deck at impact speed ``v0`` and step ``dt``
    (written to a temporary folder): does it lose the API?"""
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"in.{code}"
        path.write_text(deck_text(attrs.evolve(scene, v0=v0), code, dt)[0])
        return run_deck(path, code)
