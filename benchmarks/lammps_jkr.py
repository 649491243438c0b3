"""Cross-check with the real LAMMPS: the JKR wall impact, escape velocity by bisection.

The issue's set-up: the wall scene, ``pair granular jkr`` between API and
carrier, a Hertz wall (``fix wall/gran granular hertz/material``), Mindlin
tangential spring with mu_s, no rolling resistance, no damping (the paper's
e = 1), dt = 2e-8 s. granucoh runs the same scene with ``conventions="lammps"``
at the same fixed step, without refinement, so that both sides are the same
discretisation of the same model. Needs ``lmp`` (Debian package ``lammps``)::

    python benchmarks/lammps_jkr.py [--bond 500 5000] [--friction 0.45]

Two things of the LAMMPS version Debian ships (29 Sep 2021) are corrected in
the deck, both measured here, not assumed:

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
import math
import shutil
import subprocess
import tempfile
from pathlib import Path

from granucoh.api import make_scene
from granucoh.escape import find_escape_velocity
from granucoh.integrators import FixedStep
from granucoh.scenes.base import hertz_impact_time

DT = 2e-8

DECK = """\
units si
atom_style sphere
atom_modify map array
boundary f f f
region box block -4e-4 4e-4 -4e-4 4e-4 -2e-5 1.5e-3
create_box 1 box
create_atoms 1 single 0 0 {rc:.17g}
create_atoms 1 single {x:.17g} 0 {z:.17g}
set atom 1 diameter {dc:.17g} density {rho:.17g}
set atom 2 diameter {da:.17g} density {rho:.17g}
velocity all set 0 0 {vz:.17g}
pair_style granular
pair_coeff * * jkr {e:.17g} 0.0 {nu:.17g} {gamma:.17g} tangential mindlin {kt:.17g} 0.0 {mu:.17g}
fix move all nve/sphere
fix wall all wall/gran granular hertz/material {e_wall:.17g} 0.0 {nu:.17g} &
    tangential mindlin {kt:.17g} 0.0 {mu:.17g} zplane 0.0 NULL
comm_modify vel yes
neighbor 2e-6 bin
neigh_modify delay 0 every 1 check yes
timestep {dt:.17g}
variable r equal sqrt((x[2]-x[1])^2+(y[2]-y[1])^2+(z[2]-z[1])^2)
variable zc equal z[1]
fix stop all halt 1 v_r > {r_break:.17g} error continue
thermo_style custom step v_r v_zc
thermo {steps}
run {steps}
"""


def deck(scene, v0: float, dt: float, steps: int) -> str:
    """The LAMMPS input of the wall scene at impact speed v0."""
    api, carrier = scene.api, scene.carrier
    mat = api.material
    if carrier.material != mat or scene.wall.material != mat:
        raise ValueError("the deck assumes one material for API, carrier and wall")
    if scene.api_carrier_pair().restitution != 1.0:
        raise ValueError("the deck has no damping: LAMMPS 2021 has no restitution-based model")
    if scene.pair_coefficients or scene.rolling.name != "none":
        raise ValueError("the deck has one friction for every contact and no rolling resistance")
    rc, ra = carrier.radius, api.radius
    d_e = scene.cohesion.equilibrium_overlap(scene.api_carrier_pair())
    dist = rc + ra - d_e
    # LAMMPS's own break distance (pulloff_distance; granucoh's lammps set, tested)
    r_break = rc + ra - scene.cohesion.break_overlap(scene.api_carrier_pair())
    e, nu = mat.youngs_modulus, mat.poisson_ratio
    g_star = e / (4.0 * (2.0 - nu) * (1.0 + nu))  # G* of two equal materials
    return DECK.format(rc=rc, x=dist * math.cos(scene.theta), z=rc - dist * math.sin(scene.theta),
                       dc=2 * rc, da=2 * ra, rho=mat.density, vz=-v0, e=e, nu=nu,
                       gamma=scene.cohesion.surface_energy, kt=8.0 * g_star,
                       mu=scene.api_carrier_pair().static_friction, r_break=r_break, e_wall=e / (1.0 + nu), dt=dt, steps=steps)


def detached(scene, v0: float, dt: float, steps: int, workdir: Path) -> bool:
    """Run LAMMPS once: does the API leave the carrier? (The run halts when the
    API-carrier distance first exceeds the break distance, as granucoh's stop rule
    does; a final-state test would be fooled by an API that bounces off the wall
    and sticks again.)"""
    path = workdir / "in.wall"
    path.write_text(deck(scene, v0, dt, steps))
    out = subprocess.run(["lmp", "-in", str(path), "-log", "none", "-nocite"],
                         capture_output=True, text=True, cwd=workdir, check=True).stdout
    rows = [line.split() for line in out.splitlines()]
    last = [r for r in rows if len(r) == 3 and r[0].isdigit()][-1]
    return int(last[0]) < steps


def run_steps(scene, v0: float, dt: float) -> int:
    """Four Hertz impact times of the carrier on the wall at v0: the detachment happens
    during the impact, and the run halts there."""
    return int(4 * hertz_impact_time(scene.carrier_wall_pair(), v0) / dt)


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
    for bond in args.bond:
        for mu in args.friction:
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
