"""The contact-looped compiled kernel: the fixed step of a model of any number of contacts.

The kernel of :func:`granucoh.jit.kernels.fixed_step` holds every body and contact in
variables of its own: the quickest for the few contacts of the paper's scenes, but its
source, and the time numba takes to compile it, grow with the contacts. Above
:data:`granucoh.integrators.compiled.WRITTEN_OUT` contacts (a coated carrier, a layout of
many bodies) :func:`fixed_step` writes this kernel instead: the state in arrays, and one
loop over the contacts, in their order, that calls each contact's function with its bodies'
state, its history and its parameters. The contact functions are the written-out kernel's
(:func:`~granucoh.jit.kernels.contact_function`, one per structure: the hundreds of bonds
of a coated carrier share one), the loads are summed in the same order, the rolling
constraints take the same compiled solve (:mod:`granucoh.model.constraints`) and the stop
rule is the driver's, so the numbers are those of the NumPy path to round-off
(``tests/test_looped.py``).

Its source depends on the structures of the contacts, not on their number: which function
a contact takes, its bodies, the columns of its parameters and history, the bonds the stop
rule reads, are tables (:attr:`Generated.tables <granucoh.jit.kernels.Generated>`), so a
carrier with 10 or 1000 APIs runs one compiled kernel.
"""

from __future__ import annotations

import ast

import numpy as np

from ..integrators import driver
from ..laws.slots import ConstraintRolling
from ..model import constraints
from .evaluate import Evaluator, fingerprint
from .kernels import (HEADER, OUT_COLUMNS, Generated, _indent, _inlined, contact_function,
                      history_layout, var)
from .values import Path, Seq

__all__ = ["fixed_step", "groups", "scratch"]

#: The tables' order in the kernel's last argument.
TABLES = ("GRP", "FIRST", "SECOND", "OFF", "COL", "CONS", "IIS", "TRACK", "TBCOL", "TBRK",
          "DET", "RWALL", "RWB", "ROW")


def _key(system, n: int) -> tuple:
    """What two contacts must share to take one function (their guards decide in the end)."""
    from ..integrators.compiled import contact_key

    c = system.contacts[n]
    second = system.bodies[c.second]
    return (second.fixed, second.kind, *contact_key(c.model), tuple(c.model.history_fields()))


def _rebased(fn, system, n: int) -> dict | None:
    """The guards of function ``fn`` (generated for another contact) read for contact ``n``:
    its guards' paths rebased onto the system, if the contact passes them (else None)."""
    prefixes = fn.prefixes(system, n)
    guards = {path.rebase(prefixes): value for path, value in fn.guards.items()}
    try:
        ok = all(fingerprint(path.read([system])) == value for path, value in guards.items())
    except Exception:  # noqa: BLE001 - a path this contact does not have
        return None
    return guards if ok else None


def groups(system) -> tuple[list, list, dict]:
    """(the contact functions, the function of each contact, the kernel's guards from them):
    a contact takes the function of the first contact of its structure whose guards it
    passes, else one of its own — so a model of many alike contacts generates a few
    functions, not one per contact (38 ms each)."""
    functions, keys, group, guards = [], [], [], {}
    for n in range(len(system.contacts)):
        key = _key(system, n)
        for g, fn in enumerate(functions):
            own = _rebased(fn, system, n) if keys[g] == key else None
            if own is not None:
                group.append(g)
                guards.update(own)
                break
        else:
            fn = contact_function(system, n)
            functions.append(fn)
            keys.append(key)
            group.append(len(functions) - 1)
            guards.update({path.rebase(fn.prefixes(system, n)): value
                           for path, value in fn.guards.items()})
    return functions, group, guards


class _Layout:
    """The kernel's parameter paths (P's columns) and tables, for one model."""

    def __init__(self, model, functions, group):
        system = self.system = model.system
        root = Path.root(0)
        self.params = [root.attr("gravity")]
        self.body = len(self.params)  # per free body: 1/m, 1/I
        for b in range(len(system.free)):
            self.params += [root.attr("inv_mass").item((b, 0)),
                            root.attr("inv_inertia").item((b, 0))]
        tab = {name: [] for name in TABLES}
        self.history = history_layout(system)  # the runner's layout of HIST
        column = 0
        for n, c in enumerate(system.contacts):
            fn = functions[group[n]]
            prefixes = fn.prefixes(system, n)
            tab["GRP"].append(group[n])
            tab["FIRST"].append(system.slot[c.first])
            tab["SECOND"].append(system.slot.get(c.second, -1))
            tab["OFF"].append(len(self.params))
            self.params += [path.rebase(prefixes) for path in fn.params]
            tab["COL"].append(column)
            column += sum(width for *_, width in self.history[n])
            held = isinstance(c.model.rolling, ConstraintRolling)
            tab["CONS"].append(int(held))
            tab["IIS"].append(self._call(root, "inverse_inertia_sum",
                                         root.attr("contacts").item(n)) if held else -1)
        self.columns = column
        self._stop(model, tab)
        self.tables = tuple(np.array(tab[name], dtype=np.int64) for name in TABLES)

    def _call(self, obj: Path, method: str, *args: Path) -> int:
        """A parameter read by calling a method of the model in Python (its column)."""
        self.params.append(obj.attr(method).call(args, ()))
        return len(self.params) - 1

    def _stop(self, model, tab) -> None:
        """The stop rule's tables: the tracked bonds (contact, flag column, break overlap),
        the detach bonds (their places among the tracked), the rebounding body's wall
        contacts."""
        from ..scenes.base import _wall_contacts

        system, stop = self.system, model.stop
        tracked = list(system.tracked)
        for n in tracked:
            contact = Path.root(0).attr("contacts").item(n).attr("model").attr("normal")
            tab["TRACK"].append(n)
            tab["TBCOL"].append(next(col for name, _, col, _ in self.history[n]
                                     if name == "bonded"))
            tab["TBRK"].append(self._call(contact, "break_overlap"))
        tab["DET"] += [tracked.index(system.index(role)) for role in stop.detach_roles]
        if stop.rebound is not None:
            walls = _wall_contacts(system, stop.rebound)
            tab["RWALL"] += walls
            tab["RWB"] += [tracked.index(n) if n in tracked else -1 for n in walls]
            tab["ROW"].append(system.slot[system.body_index(stop.rebound)])


def scratch(system) -> tuple:
    """The working arrays of a looped kernel's call (:func:`granucoh.jit.kernels.scratch`'s);
    in 3-D the coupling A as its diagonal (a view with a zero stride: ``A[c, d]`` is the
    diagonal's c-th entry) and no square work arrays, which the 3-D sweeps do not read — so
    that 5000 contacts need kilobytes, not gigabytes."""
    from .kernels import scratch as written_out

    if system.space.rdim == 1:
        return written_out(system)
    nc, nf = max(len(system.contacts), 1), max(len(system.free), 1)
    diagonal = np.lib.stride_tricks.as_strided(np.zeros(nc), (nc, nc), (8, 0))
    square = np.zeros((1, 1))
    return (np.zeros((nf, 3)), np.zeros((nc, 3)), np.zeros((nc, 3)), np.zeros(nc),
            np.zeros(nc, dtype=np.int64), np.zeros(nc, dtype=np.int64), np.zeros(nf), diagonal,
            (np.zeros((nc, 3)), square, np.zeros(nc), np.zeros(nc), np.zeros(nc), square,
             np.zeros(nc)))


# --- the generated source ------------------------------------------------------------------
def _call_lines(system, fn, rep: int, alias: str, history: list) -> list[str]:
    """The loop's call of one contact function (contact ``n``, bodies ``i``, ``j``, its
    parameters from ``o``, its history from ``c``) and what it does to the arrays;
    ``history``: the HIST layout of contact ``rep``, one of the contacts it serves."""
    sp = system.space
    contact = system.contacts[rep]
    args = []
    for row, fixed in (("i", False), ("j", system.bodies[contact.second].fixed)):
        if not fixed:
            args += [f"{a}[{row}, {k}]" for a, width in (("X", sp.dim), ("V", sp.dim),
                                                       ("W", sp.rdim)) for k in range(width)]
    first = history[0][2] if history else 0
    fields = [(name, kind, column - first, width) for name, kind, column, width in history]
    for _, kind, column, width in fields:
        args += [f"H[c + {column}] != 0.0"] if kind == "flag" else [
            f"H[c + {column + q}]" for q in range(width)]
    args += ["h", *(f"P[m, o + {q}]" for q in range(len(fn.params)))]
    names, has = fn.outputs
    lines = [f"{', '.join(names)}, = {alias}({', '.join(args)})",
             "D[n] = d", "INN[n] = inn", "ON[n] = on"]
    free_j = not system.bodies[contact.second].fixed
    for a in has["force"]:
        lines.append(f"F[i, {a}] = F[i, {a}] + f_{a}")
        if free_j:
            lines.append(f"F[j, {a}] = F[j, {a}] - f_{a}")
    for stem, row, sign, present in (("t1", "i", "+", has["t1"]), ("t2", "j", "+", has["t1"]),
                                     ("r", "i", "+", has["rolling"]),
                                     ("r", "j", "-", has["rolling"])):
        if present and (row == "i" or free_j):
            lines += [f"T[{row}, {a}] = T[{row}, {a}] {sign} {stem}_{a}" for a in range(sp.rdim)]
    for name, kind, col, width in fields:
        lines += [f"G[c + {col}] = 1.0 if g_{name} else 0.0"] if kind == "flag" else [
            f"G[c + {col + q}] = g_{name}_{q}" for q in range(width)]
    if isinstance(contact.model.rolling, ConstraintRolling):
        lines += ["LM[n] = lim", *(f"RL[n, {k}] = rl_{k}" for k in range(sp.rdim)),
                  *(f"NR[n, {k}] = nr_{k}" for k in range(3))]
    return lines


class _Source:
    """The generation of one looped kernel: one evaluator for every inlined formula (its
    temporaries' names are unique over the kernel)."""

    def __init__(self, model):
        self.model, self.system = model, model.system
        sp = self.system.space
        self.dim, self.rdim = sp.dim, sp.rdim
        self.ev = Evaluator()
        self.space = self.ev.get(self.ev.root(0, self.system), "space")
        self.functions, self.group, self.guards = groups(self.system)
        self.layout = _Layout(model, self.functions, self.group)
        self.constraint = any(isinstance(c.model.rolling, ConstraintRolling)
                              for c in self.system.contacts)

    def torque_lines(self, law: str) -> list[str]:
        """A limiter or bare constraint torque of contact ``n`` onto the angular
        accelerations (System._add_torque_alpha), from its rolling rate and limit."""
        code = []
        self.ev.reset(code)
        rolling = Seq(var(f"RL[n, {k}]") for k in range(self.rdim))
        if law == "limiter":
            torque = self.ev.invoke(constraints.limiter, self.space, rolling, var("LM[n]"),
                                    var("P[m, IIS[n]]"), var("h"))
        else:
            torque = self.ev.invoke(constraints.bare, self.space, rolling, var("LM[n]"))
        torque = self.ev.assign(torque)
        lines = [ast.unparse(ast.fix_missing_locations(s)) for s in code]
        for a, part in enumerate(torque.items):
            part = ast.unparse(part.expr)
            lines += [f"ALP[i, {a}] = ALP[i, {a}] + {part} * IIV[i]",
                      "if j >= 0:", f"    ALP[j, {a}] = ALP[j, {a}] - {part} * IIV[j]"]
        return lines

    def assembly(self) -> list[str]:
        """One evaluation at the state: the contacts in their order, the accelerations, the
        rolling constraints by the treatment (the start of a run, h = 0, the bare law)."""
        lines = ["F[:nf] = 0.0", "T[:nf] = 0.0", "for n in range(nc):", "    g = GRP[n]",
                 "    i = FIRST[n]", "    j = SECOND[n]", "    o = OFF[n]", "    c = COL[n]"]
        for g, fn in enumerate(self.functions):
            rep = self.group.index(g)
            lines += [f"    {'if' if g == 0 else 'elif'} g == {g}:",
                      *_indent(_call_lines(self.system, fn, rep, f"c{g}", self.layout.history[rep]),
                              2)]
        lines += ["for b in range(nf):",
                  *(f"    A[b, {k}] = F[b, {k}] * IMV[b]" + (" - grav" if k == self.dim - 1
                                                              else "") for k in range(self.dim)),
                  *(f"    ALP[b, {k}] = T[b, {k}] * IIV[b]" for k in range(self.rdim))]
        if not self.constraint:
            return lines
        stick = ["npend = 0", "for n in range(nc):", "    if CONS[n] != 0 and INN[n]:",
                 "        PEND[npend] = n", "        npend += 1", "if npend > 0:",
                 "    for b in range(nf):",
                 *(f"        AL[b, {k}] = ALP[b, {k}]" for k in range(self.rdim)),
                 "    for q in range(npend):", "        n = PEND[q]", "        LIMS[n] = LM[n]",
                 *(f"        ROLL[n, {k}] = RL[n, {k}]" for k in range(self.rdim)),
                 *(f"        NORM[n, {k}] = NR[n, {k}]" for k in range(3) if self.rdim > 1),
                 "    order(PEND, npend, KEY, PLACES)",
                 (f"    if not solve({self.rdim == 1}, npend, PEND, PLACES, FIRST, SECOND, INV, "
                  "AFULL, AL, ROLL, NORM, LIMS, -1.0 / h, True, WORK):"), "        status = 3",
                 "        break", "    for b in range(nf):",
                 *(f"        ALP[b, {k}] = AL[b, {k}]" for k in range(self.rdim))]
        each = ["for n in range(nc):", "    if CONS[n] != 0 and INN[n]:",
                "        i = FIRST[n]", "        j = SECOND[n]"]
        return lines + ["if h > 0.0 and treat == 0:", *_indent(stick),
                        "elif h > 0.0 and treat == 1:",
                        *_indent(each + _indent(self.torque_lines("limiter"), 2)), "else:",
                        *_indent(each + _indent(self.torque_lines("bare"), 2))]

    def stop_rule(self) -> tuple[list[str], list[str], list[str]]:
        """(set-up, lines after the first evaluation, lines after every step): the driver's
        stop rule (``Outcome.update``) over the tables — every tracked bond's first break,
        a rebound, the detach bonds' event, the watch, the limits."""
        stop, system = self.model.stop, self.system
        frac_lines, frac = _inlined(self, driver.detach_fraction, var("PREV[k]"), var("D[n]"),
                                        var("P[m, TBRK[k]]"))
        setup = ["for k in range(nt):", "    BROKEN[k] = False", "    BRK[k] = np.nan"]
        start = ["for k in range(nt):", "    PREV[k] = D[TRACK[k]]"]
        each = ["for k in range(nt):", "    n = TRACK[k]",
                "    if not BROKEN[k] and not H[TBCOL[k]] != 0.0:", *_indent(frac_lines, 2),
                f"        BRK[k] = time0 + {frac} * (time - time0)", "        BROKEN[k] = True"]
        if stop.rebound is not None:
            more = self.rebound_rule()
            setup, start, each = setup + more[0], start + more[1], each + more[2]
        if stop.detach_roles:
            every = stop.mode == "all"
            pick, fill = ("max", "-np.inf") if every else ("min", "np.inf")
            each += [f"event = {fill}", f"ended = {every}", "for q in range(DET.shape[0]):",
                     "    k = DET[q]", "    if BROKEN[k]:",
                     f"        event = {pick}(event, BRK[k])",
                     *(["    else:", "        ended = False"] if every else
                       ["        ended = True"]),
                     "if ended:", "    detach_time = event", "    reason = 1", "    end = time",
                     "    break"]
        watched = system.index(stop.watch_after) if stop.watch_after else None
        if watched is not None:
            start += [f"prev_touch = D[{watched}]", f"was_on = ON[{watched}]"]
            lines, leave = _inlined(self, driver.leave_fraction, var("prev_touch"),
                                        var(f"D[{watched}]"))
            each += [f"if was_on and not ON[{watched}] and math.isnan(leave):",
                     *_indent(lines), f"    leave = time0 + {leave} * (time - time0)",
                     "    t_stop = leave + watch * tau", f"prev_touch = D[{watched}]",
                     f"was_on = ON[{watched}]"]
        each += ["for k in range(nt):", "    PREV[k] = D[TRACK[k]]",
                 "if time >= t_stop or time >= t_cap or time >= t_time:",
                 "    reason = 2 if time >= t_stop else (3 if time >= t_cap else 4)",
                 "    end = time", "    break"]
        first_watch = "np.inf" if watched is not None else "watch * tau"
        cap = "cap_factor * tau if cap_factor > 0 else t_stop" if watched is not None \
            else "t_stop"
        setup = [f"t_stop = {first_watch}", f"t_cap = {cap}", "t_time = LIM[m, 6]",
                 "prev_touch = 0.0", "was_on = False", *setup]
        return setup, start, each

    def rebound_rule(self) -> tuple[list[str], list[str], list[str]]:
        """The driver's ``Outcome._rebounded`` over the body's wall contacts (RWALL; RWB their
        places among the tracked bonds, -1 for a contact without a bond flag)."""
        brk_lines, brk = _inlined(self, driver.detach_fraction, var("PW[q]"), var("D[n]"),
                                      var("P[m, TBRK[k]]"))
        leave_lines, leave = _inlined(self, driver.leave_fraction, var("PW[q]"), var("D[n]"))
        flag = "H[TBCOL[RWB[q]]] != 0.0 if RWB[q] >= 0 else False"
        setup = ["touched = False", "for q in range(nw):", "    WEND[q] = np.nan"]
        start = ["for q in range(nw):", "    PW[q] = D[RWALL[q]]", f"    PB[q] = {flag}"]
        each = ["for q in range(nw):", "    n = RWALL[q]", "    k = RWB[q]", "    if k >= 0:",
                "        if PB[q] and not H[TBCOL[k]] != 0.0:", *_indent(brk_lines, 3),
                f"            WEND[q] = time0 + {brk} * (time - time0)",
                "    elif PW[q] > 0 and D[n] <= 0:", *_indent(leave_lines, 2),
                f"        WEND[q] = time0 + {leave} * (time - time0)",
                "acting = False", "for q in range(nw):", "    acting = acting or ON[RWALL[q]]",
                f"if touched and not acting and V[ROW[0], {self.dim - 1}] > 0:",
                "    last = -np.inf", "    unknown = False", "    for q in range(nw):",
                "        if math.isnan(WEND[q]):", "            unknown = True", "        else:",
                "            last = max(last, WEND[q])",
                "    detach_time = time if unknown else last", "    reason = 1",
                "    end = time", "    break", "touched = touched or acting",
                "for q in range(nw):", "    PW[q] = D[RWALL[q]]", f"    PB[q] = {flag}"]
        return setup, start, each


def _member(t: _Source, setup: list[str]) -> list[str]:
    """A member's set-up: its parameters, state and limits."""
    dim, rdim = t.dim, t.rdim
    lines = ["grav = P[m, 0]", "for b in range(nf):", f"    IMV[b] = P[m, {t.layout.body} + 2 * b]",
             f"    IIV[b] = P[m, {t.layout.body} + 2 * b + 1]",
             *(f"    X[b, {k}] = POS[m, b, {k}]" for k in range(dim)),
             *(f"    V[b, {k}] = VEL[m, b, {k}]" for k in range(dim)),
             *(f"    W[b, {k}] = SPIN[m, b, {k}]" for k in range(rdim)),
             *(f"    A[b, {k}] = 0.0" for k in range(dim)),
             *(f"    ALP[b, {k}] = 0.0" for k in range(rdim)),
             "for q in range(ncol):", "    H[q] = HIST[m, q]",
             "tau = LIM[m, 0]", "watch = LIM[m, 1]", "cap_factor = LIM[m, 2]",
             "max_steps = LIM[m, 3]", "dt = LIM[m, 4]", "treat = LIM[m, 5]"]
    if t.constraint and rdim == 1:
        lines += ["for b in range(nf):", "    INV[b] = IIV[b]",
                  "coupling(FIRST, SECOND, INV, AFULL)"]
    elif t.constraint:  # 3-D: the sweeps read A's diagonal only (scratch: a diagonal)
        lines += ["for b in range(nf):", "    INV[b] = IIV[b]", "for n in range(nc):",
                  "    i = FIRST[n]", "    j = SECOND[n]",
                  "    AFULL[n, n] = INV[i] + INV[j] if j >= 0 else INV[i]"]
    return lines + ["half = 0.5 * dt", "time = 0.0", "time0 = 0.0", "steps = 0", "status = 0",
                    "reason = 0", "detach_time = np.nan", "leave = np.nan", "end = np.nan",
                    *setup, "first = True", "h = 0.0"]


def _loop(t: _Source, start: list[str], each: list[str]) -> list[str]:
    """The member's steps: velocity Verlet (the written-out kernel's), the stop rule."""
    dim, rdim = t.dim, t.rdim
    kick = ["for b in range(nf):", *(f"    V[b, {k}] = V[b, {k}] + half * A[b, {k}]"
                                     for k in range(dim)),
            *(f"    W[b, {k}] = W[b, {k}] + half * ALP[b, {k}]" for k in range(rdim))]
    drift = ["for b in range(nf):", *(f"    X[b, {k}] = X[b, {k}] + dt * V[b, {k}]"
                                      for k in range(dim))]
    finite = " and ".join(f"math.isfinite(V[b, {k}])" for k in range(dim))
    return ["if first:", "    h = 0.0", "else:", "    if steps >= max_steps:",
            "        status = 2", "        end = time", "        break", *_indent(kick),
            *_indent(drift), "    h = dt", *t.assembly(),
            "for q in range(ncol):", "    H[q] = G[q]", "if first:", "    first = False",
            *_indent(start), "    continue", *kick, "time0 = time", "time = time + dt",
            "steps += 1", "ok = True", "for b in range(nf):", f"    if not ({finite}):",
            "        ok = False", "if not ok:", "    status = 1", "    end = time", "    break",
            *each]


def fixed_step(model) -> Generated:
    """The contact-looped fixed-step kernel of ``model`` (see the module notes): the same
    signature, parameters, state layout and outcome rows as the written-out kernel's, with
    the tables in the last element of its working arrays."""
    t = _Source(model)
    setup, start, each = t.stop_rule()
    member = _member(t, setup)
    loop = _loop(t, start, each)
    out = ["OUT[m, 0] = reason", "OUT[m, 1] = detach_time", "OUT[m, 2] = leave",
           "OUT[m, 3] = end", "OUT[m, 4] = steps", "OUT[m, 5] = status",
           "for k in range(nt):", f"    OUT[m, {OUT_COLUMNS} + 2 * k] = 1.0 if BROKEN[k] else 0.0",
           f"    OUT[m, {OUT_COLUMNS} + 2 * k + 1] = BRK[k]"]
    imports = [f"from {fn.module.__name__} import contact as c{g}"
               for g, fn in enumerate(t.functions)]
    arrays = ["nf = POS.shape[1]", "nc = GRP.shape[0]", "nt = TRACK.shape[0]",
              "nw = RWALL.shape[0]", "ncol = HIST.shape[1]",
              *(f"{a} = np.zeros((max(nf, 1), 3))" for a in ("X", "V", "W", "F", "T", "A",
                                                            "ALP")),
              "IMV = np.zeros(max(nf, 1))", "IIV = np.zeros(max(nf, 1))",
              "D = np.zeros(nc)", "INN = np.zeros(nc, dtype=np.bool_)",
              "ON = np.zeros(nc, dtype=np.bool_)", "LM = np.zeros(nc)",
              "RL = np.zeros((nc, 3))", "NR = np.zeros((nc, 3))",
              "H = np.zeros(ncol)", "G = np.zeros(ncol)", "PREV = np.zeros(max(nt, 1))",
              "BROKEN = np.zeros(max(nt, 1), dtype=np.bool_)", "BRK = np.zeros(max(nt, 1))",
              "PW = np.zeros(max(nw, 1))", "PB = np.zeros(max(nw, 1), dtype=np.bool_)",
              "WEND = np.zeros(max(nw, 1))"]
    lines = [*HEADER, *imports, "", "",
             "@njit(cache=True, nogil=True, error_model='numpy')",
             "def run(lo, hi, POS, VEL, SPIN, HIST, P, LIM, KEY, OUT, S):",
             "    AL, ROLL, NORM, LIMS, PEND, PLACES, INV, AFULL, WORK, TAB = S",
             f"    {', '.join(TABLES)} = TAB", *_indent(arrays),
             "    for m in range(lo, hi):", *_indent(member, 2), "        while True:",
             *_indent(loop, 3), *_indent(out, 2), ""]
    guards = {**t.ev.guards, **t.guards}
    generated = Generated("\n".join(lines), tuple(t.layout.params), guards,
                          (t.layout.history, t.layout.columns), "fixed_step")
    generated.tables = t.layout.tables
    return generated
