"""Show-me functions: a network as JSON-ready data and as text (for `abba inspect`)."""

from __future__ import annotations

from typing import Any

from .network import Network
from .spec import Params


def describe(network: Network) -> dict[str, Any]:
    """Modules, conditions, goals, params and derived links as plain data."""
    spec = network.spec
    modules = []
    for m in spec.modules:
        modules.append({
            "name": m.name,
            "preconditions": [str(p) for p in m.preconditions],
            "reflex": str(m.reflex) if m.reflex else None,
            "correlations": {c: round(v, 6) for c, v in network.correlations_of(m.name).items()
                             if v != 0.0},
            "initial_correlations": dict(m.correlations),
            "fixed": sorted(m.fixed),
            "track": None if m.track is None else list(m.track),
            "add": list(m.add),
            "delete": list(m.delete),
        })
    return {
        "params": {name: getattr(spec.params, name) for name in Params.names()},
        "conditions": list(spec.conditions),
        "modules": modules,
        "goals": [{"condition": str(g.literal), "kind": g.kind, "retired": retired}
                  for g, retired in network.goals],
        "links": [{"kind": k, "source": s, "target": t, "literal": l, "weight": round(w, 6)}
                  for k, s, t, l, w in network.links()],
    }


def render_text(network: Network, title: str = "") -> str:
    """A readable summary of a network: one block per section."""
    d = describe(network)
    lines = [title] if title else []
    lines.append("params: " + ", ".join(f"{k}={v}" for k, v in d["params"].items()))
    lines.append(f"conditions ({len(d['conditions'])}): " + ", ".join(d["conditions"]))
    lines.append(f"modules ({len(d['modules'])}):")
    for m in d["modules"]:
        extra = f"  reflex on {m['reflex']}" if m["reflex"] else ""
        lines.append(f"  {m['name']}: pre [{', '.join(m['preconditions'])}]{extra}")
        if m["correlations"]:
            corr = ", ".join(f"{c} {v:+.3f}" for c, v in m["correlations"].items())
            lines.append(f"      correlations: {corr}")
        if m["add"] or m["delete"]:
            lines.append(f"      add [{', '.join(m['add'])}]  delete [{', '.join(m['delete'])}]")
    lines.append(f"goals ({len(d['goals'])}):")
    for g in d["goals"]:
        lines.append(f"  {g['condition']} ({g['kind']}{', retired' if g['retired'] else ''})")
    lines.append(f"derived links ({len(d['links'])}):")
    for link in d["links"]:
        lines.append(f"  {link['kind']:<12} {link['source']} -> {link['target']}"
                     f"  via {link['literal']}  W={link['weight']:.3f}")
    return "\n".join(lines)
