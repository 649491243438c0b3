"""Cross-check with the real LAMMPS: the JKR wall impact, escape velocity by bisection.

The issue's set-up: the wall scene, ``pair granular jkr`` between API and
carrier, a Hertz wall (``fix wall/gran granular hertz/material``), Mindlin
tangential spring with mu_s, no rolling resistance, no damping (the paper's
e = 1), dt = 2e-8 s. granucoh runs the same scene with ``conventions="lammps"``
at the same fixed step, without refinement, so that both sides are the same
discretisation of the same model. Needs ``lmp`` (Debian package ``lammps``)::

    python benchmarks/lammps_jkr.py [--bond 500 5000] [--friction 0.45]

Two things of the LAMMPS version Debian ships (29 Sep 2021) are corrected in
the deck written by :mod:`granucoh.outputs.export`, both measured here, not assumed:

* ``fix wall/gran`` mixes the wall modulus as E / (2 (1 - nu)) instead of
  E / (2 (1 - nu^2)) (fixed in later LAMMPS): the deck passes
  E (1 - nu) / (1 - nu^2) = E / (1 + nu) for the wall, so that its E* is the
  Hertz one (checked: the carrier's largest overlap on the wall then agrees
  with Hertz theory to 1e-5);
* ``tangential mindlin NULL`` on the wall takes 4 (2 - nu)(1 + nu) / E as
  k_t; the deck gives k_t = 8 G* explicitly on both the pair and the wall.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

import attrs

from granucoh.api import make_scene
from granucoh.studies.escape import find_escape_velocity
from granucoh.outputs.export import deck_text, run_deck, run_steps
from granucoh.core.progress import steps
from granucoh.integrators import FixedStep

DT = 2e-8

def detached(scene, v0: float, dt: float, steps: int, workdir: Path) -> bool:
    """Run LAMMPS once on granucoh's exported deck (:mod:`granucoh.outputs.export`): does the API
    leave the carrier? (The deck's verdict is granucoh's stop rule: the API-carrier distance
    ever beyond the break distance.)"""
    path = workdir / "in.lammps"
    path.write_text(deck_text(attrs.evolve(scene, v0=v0), "lammps", dt, steps)[0])
    return run_deck(path, "lammps")


def lammps_escape(scene, lo: float, hi: float, dt: float, rel: float = 2e-4) -> tuple:
    steps = run_steps(scene, lo, dt)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        if detached(scene, lo, dt, steps, work) or not detached(scene, hi, dt, steps, work):
            raise RuntimeError(f"bracket [{lo}, {hi}] m/s does not hold in LAMMPS")
        while hi - lo > rel * hi:
            mid = 0.5 * (lo + hi)
            if detached(scene, mid, dt, steps, work):
                hi = mid
            else:
                lo = mid
    return lo, hi


def granucoh_escape(bond: float, friction: float, conventions: str = "lammps"):
    scene = make_scene(scene="wall", law="jkr", bond=bond, rolling="none",
                       conventions=conventions, friction=friction)
    result = find_escape_velocity(scene, integrator=FixedStep(dt=DT), estimate=False,
                                  accuracy=1e-4)
    return scene, result


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--bond", type=float, nargs="+", default=[500.0, 5000.0])
    p.add_argument("--friction", type=float, nargs="+", default=[0.45, 0.0])
    args = p.parse_args(argv)
    if shutil.which("lmp") is None:
        raise SystemExit("lmp not found: apt-get install lammps")
    print(f"{'Bo':>7} {'mu_s':>5} {'LAMMPS v_e (m/s)':>21} {'granucoh lammps set':>21} "
          f"{'diff':>7} {'paper set':>9} {'diff':>7}")
    cases = [(b, m) for b in args.bond for m in args.friction]
    for bond, mu in steps(cases, "LAMMPS cross-check", "case"):
        scene, ours = granucoh_escape(bond, mu)
        v = float(ours.escape_velocity)
        paper = float(granucoh_escape(bond, mu, "paper")[1].escape_velocity)
        lo, hi = lammps_escape(scene, 0.8 * v, 1.25 * v, DT)
        mid = 0.5 * (lo + hi)
        print(f"{bond:7.0f} {mu:5.2f} {lo:10.6f}-{hi:<10.6f} "
              f"{float(ours.low):10.6f}-{float(ours.high):<10.6f} {(v - mid) / mid:+7.2%} "
              f"{paper:9.6f} {(paper - mid) / mid:+7.2%}")


if __name__ == "__main__":
    main()
