"""A straightforward per-link pure-Python reading of ../shared/spec/abba.md.

Slow and plain on purpose: the vectorised engine in abba/ is tested against it, and the
benchmark uses it as the baseline. It covers everything the engine does: literals,
tracked pairs with priors, decay and fixed values, the six rules with the abba and the
maes1989 denominators, both normalisations, selection with threshold decay and
persistence, reflexes, reset_on_select, finish() with the refractory period.
"""

from __future__ import annotations

from dataclasses import dataclass, field

DEFAULTS = {"pi": 20.0, "theta": 45.0, "phi": 20.0, "gamma": 70.0, "delta": 50.0,
            "confidence_threshold": 0.5, "correlation_threshold": 0.5, "rules": "abba",
            "reset_on_select": False, "normalise": "always", "prior_strength": 4.0,
            "dt": 0.01, "refractory_s": 1.0}

Lit = tuple[str, bool]


def lit_of(text: str) -> Lit:
    text = text.strip()
    return (text[4:].strip(), True) if text.startswith("not ") else (text, False)


@dataclass
class Mod:
    name: str
    pre: list[Lit]
    reflex: Lit | None
    tracked: set[str]
    fixed: dict[str, float] = field(default_factory=dict)
    add: list[str] = field(default_factory=list)
    delete: list[str] = field(default_factory=list)


class ReferenceNetwork:
    def __init__(self, spec: dict) -> None:
        self.p = dict(DEFAULTS, **(spec.get("params") or {}))
        self.conds = list(spec["conditions"])
        self.maes = self.p["rules"] == "maes1989"
        self.mods: list[Mod] = []
        self.counts: dict[tuple[str, str], list[float]] = {}
        for m in spec["modules"]:
            init = dict(m.get("correlations") or {})
            fixed_names = list(m.get("fixed") or [])
            if self.maes:
                fixed = {c: 1.0 for c in m.get("add", [])}
                fixed.update({c: -1.0 for c in m.get("delete", [])})
                tracked: set[str] = set()
            else:
                fixed = {c: float(init.get(c, 0.0)) for c in fixed_names}
                track = m.get("track")
                tracked = set(self.conds) if track is None else set(track) | set(init)
                tracked -= set(fixed)
            mod = Mod(m["name"], [lit_of(x) for x in m.get("preconditions") or []],
                      lit_of(m["reflex"]) if m.get("reflex") else None, tracked, fixed,
                      list(m.get("add") or []), list(m.get("delete") or []))
            self.mods.append(mod)
            n0 = self.p["prior_strength"]
            for c in tracked:
                if c in init:
                    w = float(init[c])
                    if w >= 0:
                        self.counts[(mod.name, c)] = [w * n0, 0.0, (1 - w) * n0 / 2, (1 - w) * n0 / 2]
                    else:
                        self.counts[(mod.name, c)] = [0.0, -w * n0, (1 + w) * n0 / 2, (1 + w) * n0 / 2]
                else:
                    self.counts[(mod.name, c)] = [0.0, 0.0, 0.0, 0.0]
        self.by_name = {m.name: m for m in self.mods}
        self.with_pre: dict[Lit, list[Mod]] = {}
        for m in self.mods:
            for l in m.pre:
                self.with_pre.setdefault(l, []).append(m)
        self.goals = [(lit_of(g["condition"]), g.get("kind", "once")) for g in spec.get("goals") or []]
        self.retired: set[int] = set()
        self.C = {c: 0.0 for c in self.conds}
        self.A = {m.name: 0.0 for m in self.mods}
        self.threshold = float(self.p["theta"])
        self.active: str | None = None
        self.record: dict[str, bool] = {}
        self.t = 0
        self.blocked_until = {m.name: -1 for m in self.mods}
        self.last_inputs: dict[str, dict[str, float]] = {}
        self.finished: tuple[str, dict[str, bool]] | None = None

    # ---- truth and correlations
    def true(self, lit: Lit) -> bool:
        c, neg = lit
        return (self.C[c] <= self.p["confidence_threshold"]) if neg else \
            (self.C[c] > self.p["confidence_threshold"])

    def conf(self, lit: Lit) -> float:
        return 1.0 - self.C[lit[0]] if lit[1] else self.C[lit[0]]

    def corr_cond(self, m: str, c: str) -> float:
        mod = self.by_name[m]
        if c in mod.fixed:
            return mod.fixed[c]
        if (m, c) not in self.counts:
            return 0.0
        bt, bf, rt, rf = self.counts[(m, c)]
        n = bt + bf + rt + rf
        return 0.0 if n == 0 else (2 * bt + rt) / (2 * n) - (2 * bf + rf) / (2 * n)

    def corr(self, m: str, lit: Lit) -> float:
        v = self.corr_cond(m, lit[0])
        return -v if lit[1] else v

    def ready(self, mod: Mod) -> bool:
        return all(self.true(l) for l in mod.pre)

    def links(self):
        """Every link, found per correlated (CM, condition) pair and per precondition."""
        R = self.p["correlation_threshold"]
        succ, conf = [], []
        for m in self.mods:
            for c in sorted(set(m.fixed) | m.tracked):
                for neg in (False, True):
                    lit = (c, neg)
                    v = self.corr(m.name, lit)
                    for other in self.with_pre.get(lit, []):
                        if other is m:
                            continue
                        if v > R:
                            succ.append((m.name, other.name, lit, v))
                        elif v < -R:
                            conf.append((other.name, m.name, lit, -v))
        return succ, conf

    # ---- one step
    def step(self, inputs: dict[str, float]):
        p, R = self.p, self.p["correlation_threshold"]
        self.C.update({k: float(v) for k, v in inputs.items()})
        self.t += 1
        if self.finished is not None:        # the sample of a CM that finished last step
            self.active, self.record = self.finished
            self._sample(self.active)
            self.active, self.finished = None, None
        if p["reset_on_select"] and self.active is not None:
            self._sample(self.active)
            self.active = None
        for i, (lit, kind) in enumerate(self.goals):
            if kind == "once" and self.true(lit):
                self.retired.add(i)
        succ, conf = self.links()
        names = [m.name for m in self.mods]
        mods = self.by_name
        A0 = dict(self.A)
        ready = {m.name: self.ready(m) for m in self.mods}
        rule = {n: {k: 0.0 for k in ("situation", "goals", "protection", "successors",
                                     "predecessors", "conflictors")} for n in names}
        act: dict[str, set] = {n: set() for n in names}
        inh: dict[str, set] = {n: set() for n in names}
        goal_act, goal_inh = [], []
        for i, (lit, kind) in enumerate(self.goals):
            if i in self.retired:
                continue
            if not self.true(lit):
                t = [n for n in names if self.corr(n, lit) > R]
                goal_act.append((lit, t))
                for n in t:
                    act[n].add(lit)
            elif kind == "permanent":
                t = [n for n in names if self.corr(n, lit) < -R]
                goal_inh.append((lit, t))
                for n in t:
                    inh[n].add(lit)
        if self.maes:
            D = {n: len(mods[n].add) for n in names}
            E = {n: len(mods[n].delete) for n in names}
            S = {n: len(mods[n].pre) for n in names}
        else:
            d_lits: dict[str, set] = {n: set(act[n]) for n in names}
            e_lits: dict[str, set] = {n: set(inh[n]) for n in names}
            s_lits: dict[str, set] = {n: set() for n in names}
            for (a, b, l, _w) in succ:
                d_lits[a].add(l)
                s_lits[b].add(l)
            for (_x, y, l, _w) in conf:
                e_lits[y].add(l)
            D = {n: len(v) for n, v in d_lits.items()}
            E = {n: len(v) for n, v in e_lits.items()}
            S = {n: len(v) for n, v in s_lits.items()}
        n_from: dict[tuple, int] = {}
        n_into: dict[tuple, int] = {}
        for (a, b, l, _w) in succ:
            n_from[(a, l)] = n_from.get((a, l), 0) + 1
            n_into[(b, l)] = n_into.get((b, l), 0) + 1
        n_conf: dict[tuple, int] = {}
        true_conf: set[tuple[str, str]] = set()
        for (x, y, l, _w) in conf:
            n_conf[(x, l)] = n_conf.get((x, l), 0) + 1
            if self.true(l):
                true_conf.add((x, y))
        for m in self.mods:
            for l in m.pre:
                if self.true(l):
                    n_l = len(self.with_pre[l])
                    rule[m.name]["situation"] += self.conf(l) * p["phi"] / n_l / len(m.pre)
        for lit, t in goal_act:
            for n in t:
                rule[n]["goals"] += self.corr(n, lit) * p["gamma"] / len(t) / D[n]
        for lit, t in goal_inh:
            for n in t:
                rule[n]["protection"] -= -self.corr(n, lit) * p["delta"] / len(t) / E[n]
        for (a, b, l, w) in succ:
            if (ready[a] or a == self.active) and not self.true(l):
                rule[b]["successors"] += A0[a] * (p["phi"] / p["gamma"]) * w / n_from[(a, l)] / S[b]
            if b != self.active and not self.true(l):
                rule[a]["predecessors"] += A0[b] * w / n_into[(b, l)] / D[a]
        for (x, y, l, w) in conf:
            if not self.true(l):
                continue
            if (y, x) in true_conf and A0[y] > A0[x]:
                continue
            rule[y]["conflictors"] -= A0[x] * (p["delta"] / p["gamma"]) * w / n_conf[(x, l)] / E[y]
        self.last_inputs = rule
        A = {n: max(0.0, A0[n] + sum(rule[n].values())) for n in names}
        total = sum(A.values())
        target = p["pi"] * len(names)
        if total > 0 and (p["normalise"] == "always" or total > target):
            A = {n: v * target / total for n, v in A.items()}
        # selection
        selectable = {n: self.blocked_until[n] < self.t for n in names}
        new, selected = None, False
        reflexes = [m.name for m in self.mods if m.reflex and ready[m.name]
                    and self.true(m.reflex) and selectable[m.name]]
        if reflexes:
            new, selected = reflexes[0], True
        else:
            cands = [n for n in names if ready[n] and selectable[n] and A[n] >= self.threshold]
            if cands:
                best = max(A[n] for n in cands)
                new, selected = next(n for n in cands if A[n] == best), True
                self.threshold = p["theta"]
            else:
                self.threshold *= 0.9
                if self.active is not None and ready[self.active]:
                    new = self.active
        if selected and p["reset_on_select"]:
            A[new] = 0.0
        self.A = A
        if new != self.active:
            if self.active is not None:
                self._sample(self.active)
            if new is not None:
                self.record = {c: self.C[c] > p["confidence_threshold"] for c in self.conds}
            self.active = new
        return self.active, dict(self.A), self.threshold

    def finish(self, name: str) -> None:
        if self.active == name:
            self.finished = (name, self.record)
            self.active = None
        self.blocked_until[name] = self.t + int(round(self.p["refractory_s"] / self.p["dt"]))

    def _sample(self, m: str) -> None:
        T = self.p["confidence_threshold"]
        mod = self.by_name[m]
        for c in mod.tracked:
            then, now = self.record[c], self.C[c] > T
            k = 0 if (not then and now) else 1 if (then and not now) else 2 if then else 3
            cnt = self.counts[(m, c)]
            n = cnt[0] + cnt[1] + cnt[2] + cnt[3]
            if n > 0:
                for i in range(4):
                    cnt[i] *= n / (n + 1)
            cnt[k] += 1.0
