"""Engine behaviour that a mutation review (session 18: 120 mutants of `abba/`, 64
survived the engine's tests, none caught by the conformance checker) found unpinned:
goals sharing a literal, conditions added at run time, `remove_goal`, the bulk
confidence check, the spec's defaults, refractory rounding, the network file's checks
and round trip, YAML details and the display. Each expected value is worked out by hand
in the test; the comment names the mutant it kills (the review's labels)."""
import pytest

from abba import Network, NetworkError
from abba.display import describe, render_text


def test_add_condition_keeps_pairs_grouped_by_module():          # C9, N4
    net = Network.from_dict({"conditions": ["a", "b"], "modules": [
        {"name": "M", "preconditions": ["a"], "reflex": "a"},
        {"name": "N", "preconditions": ["not a"]},
        {"name": "T", "preconditions": ["b"], "track": ["b"]}]})
    net.add_condition("c")
    assert set(net.correlations_of("M")) == {"a", "b", "c"}
    assert set(net.correlations_of("N")) == {"a", "b", "c"}
    assert set(net.correlations_of("T")) == {"b"}
    assert net.step({"a": 1, "c": 0}).active == "M"
    net.step({"a": 0, "c": 1})
    assert net.correlation("M", "c") == 1.0       # F -> T: Bt = 1
    assert net.correlation("M", "a") == -1.0      # T -> F: Bf = 1
    assert net.correlation("M", "b") == -0.5      # F -> F: Rf = 1


def test_condition_added_while_active_counts_as_false_in_the_record():   # N5
    net = Network.from_dict({"conditions": ["a"], "modules": [
        {"name": "M", "preconditions": ["a"], "reflex": "a"}]})
    assert net.step({"a": 1}).active == "M"
    net.add_condition("c")
    net.step({"a": 0, "c": 1})
    assert net.correlation("M", "c") == 1.0       # Bt, not Rt (0.5)


def test_condition_added_while_a_sample_is_pending():            # N20
    net = Network.from_dict({"params": {"theta": 5}, "conditions": ["a"], "modules": [
        {"name": "M", "preconditions": ["a"]}]})
    assert net.step({"a": 1}).active == "M"
    net.finish("M")
    net.add_condition("c")
    net.step({"c": 1})
    assert net.correlation("M", "c") == 1.0


@pytest.mark.parametrize("with_link", [False, True])
def test_two_goals_on_one_literal_count_it_once_in_d(with_link):   # R2, G2
    mods = [{"name": "P", "preconditions": [], "correlations": {"g": 0.8}}]
    if with_link:
        mods.append({"name": "S", "preconditions": ["g"]})
    net = Network.from_dict({"params": {"gamma": 70}, "conditions": ["g"], "modules": mods,
                             "goals": [{"condition": "g", "kind": "once"},
                                       {"condition": "g", "kind": "permanent"}]})
    net.step({})
    # each goal activates only P (n_g = 1); D(P) = |{g}| = 1: 2 * 0.8 * 70 = 112
    assert net.explain()["P"]["goals"] == pytest.approx(112.0)


def test_remove_goal_keeps_the_other_goals_and_their_retirement():   # N7, N8
    net = Network.from_dict({"conditions": ["a", "g", "h"], "modules": [
        {"name": "M", "preconditions": ["a"], "correlations": {"g": 0.9, "h": 0.9}}],
        "goals": [{"condition": "g", "kind": "once"}, {"condition": "h", "kind": "once"}]})
    net.step({"g": 1})                             # g achieved: retired
    net.remove_goal("h")
    assert [(str(g.literal), r) for g, r in net.goals] == [("g", True)]
    net.step({"g": 0})
    assert net.explain()["M"]["goals"] == 0.0     # 63 if g were pulling again


def test_many_confidences_are_checked_too():                     # N10
    conds = [f"c{i}" for i in range(40)]
    net = Network.from_dict({"conditions": conds, "modules": [{"name": "M", "preconditions": ["c0"]}]})
    good = {c: 0.5 for c in conds}
    with pytest.raises(ValueError, match="outside"):
        net.step({**good, "c7": 1.5})
    with pytest.raises(ValueError, match="outside"):
        net.step({**good, "c7": float("nan")})
    with pytest.raises(ValueError, match="unknown condition 'zz'"):
        net.step({**good, "zz": 0.5})
    assert net.steps == 0


def test_spec_defaults():                                          # P1, P3
    net = Network.from_dict({"conditions": ["go", "x"], "modules": [
        {"name": "M", "preconditions": ["go"], "reflex": "go", "correlations": {"x": 0.5}}]})
    assert net.params.prior_strength == 4 and net.params.correlation_threshold == 0.5
    assert net.params.refractory_s == 1.0
    net.step({"go": 1, "x": 0})
    net.step({"go": 0, "x": 1})
    # N0 = 4: [2, 0, 1, 1] * 4/5 + Bt -> [2.6, 0, .8, .8]: 5.2 / 8.4
    assert net.correlation("M", "x") == pytest.approx(5.2 / 8.4)


def test_default_r_makes_no_link_at_045():                       # P3
    net = Network.from_dict({"conditions": ["a", "b"], "modules": [
        {"name": "P", "preconditions": ["a"], "correlations": {"b": 0.45}},
        {"name": "S", "preconditions": ["b"]}]})
    assert net.links() == []


def test_refractory_rounds_to_steps():                           # P6
    net = Network.from_dict({"params": {"theta": 5, "dt": 0.1, "refractory_s": 0.3},
                             "conditions": ["a"], "modules": [{"name": "M", "preconditions": ["a"]}]})
    assert net.step({"a": 1}).active == "M"
    net.finish("M")
    assert [net.step({}).active for _ in range(4)] == [None, None, None, "M"]


def test_describe_and_render_text():                              # D1-D6
    net = Network.from_dict({"conditions": ["a", "b", "g"], "modules": [
        {"name": "P", "preconditions": ["a"], "reflex": "a", "correlations": {"b": 0.8}},
        {"name": "S", "preconditions": ["b"]}], "goals": [{"condition": "g", "kind": "once"}]})
    net.step({"g": 1})
    d = describe(net)
    assert d["modules"][0]["correlations"] == {"b": 0.8}
    assert d["modules"][0]["initial_correlations"] == {"b": 0.8}
    assert d["goals"] == [{"condition": "g", "kind": "once", "retired": True}]
    assert d["links"] == [
        {"kind": "successor", "source": "P", "target": "S", "literal": "b", "weight": 0.8},
        {"kind": "predecessor", "source": "S", "target": "P", "literal": "b", "weight": 0.8}]
    net2 = Network.from_dict({"conditions": ["a", "b"], "modules": [
        {"name": "P", "preconditions": ["a"], "correlations": {"b": 0.876543}},
        {"name": "S", "preconditions": ["b"]}]})
    assert describe(net2)["links"][0]["weight"] == pytest.approx(0.876543, abs=1e-9)
    text = render_text(net)
    assert "  P: pre [a]  reflex on a" in text
    assert "  successor    P -> S  via b  W=0.800" in text


def test_to_dict_round_trips_correlations_fixed_track():        # F18-F20
    spec = {"conditions": ["a", "b"], "modules": [
        {"name": "M", "preconditions": ["a"], "correlations": {"b": 0.7}, "fixed": ["b"], "track": ["a"]}]}
    back = Network.from_dict(Network.from_dict(spec).to_dict())
    assert back.correlation("M", "b") == 0.7
    assert set(back.correlations_of("M")) == {"a", "b"}
    assert back.module("M").fixed == frozenset({"b"}) and back.module("M").track == ("a",)


def test_default_goal_kind_is_once():                           # F15
    net = Network.from_dict({"conditions": ["g"], "modules": [{"name": "M", "preconditions": []}],
                             "goals": [{"condition": "g"}]})
    assert net.goals[0][0].kind == "once"


BAD = [
    ({"params": {"gamma": 0}}, "params.gamma"), ({"params": {"dt": 0}}, "params.dt"),
    ({"params": {"prior_strength": 0}}, "params.prior_strength"),
    ({"params": {"phi": -1}}, "params.phi"),
    ({"params": {"correlation_threshold": 1.5}}, "params.correlation_threshold"),
    ({"params": {"theta": True}}, "params.theta"),
    ({"params": {"theta": float("nan")}}, "params.theta"),
    ({"params": {"reset_on_select": 1}}, "params.reset_on_select"),
    ({"params": {"rules": "maes"}}, "params.rules"),
    ({"conditions": ["a", "a"]}, "conditions[1]"), ({"conditions": []}, "conditions"),
    ({"conditions": ["a b"]}, "conditions[0]"), ({"modules": []}, "modules"),
    ({"modules": [{"name": "M", "preconditions": ["a", "a"]}]}, "modules[0].preconditions"),
    ({"modules": [{"name": "M", "track": ["a", "a"]}]}, "modules[0].track"),
    ({"modules": [{"name": "M", "add": ["a"]}]}, "modules[0].add"),
    ({"params": {"rules": "maes1989"}, "modules": [{"name": "M", "preconditions": ["not a"]}]},
     "modules[0].preconditions[0]"),
    ({"params": {"rules": "maes1989"}, "modules": [{"name": "M", "correlations": {"a": 1}}]},
     "modules[0].correlations"),
    ({"params": {"rules": "maes1989"}, "modules": [{"name": "M", "add": ["a"], "delete": ["a"]}]},
     "modules[0].delete"),
    ({"params": {"rules": "maes1989"}, "goals": [{"condition": "not a"}]}, "goals[0].condition"),
    ({"extra": 1}, "extra"), ({"goals": [{"condition": "a", "colour": 1}]}, "goals[0].colour"),
]


@pytest.mark.parametrize("change,key", BAD)
def test_bad_mappings(change, key):
    base = {"conditions": ["a"], "modules": [{"name": "M", "preconditions": ["a"]}]}
    with pytest.raises(NetworkError) as info:
        Network.from_dict({**base, **change})
    assert info.value.path_text == key


def test_run_time_api_checks():                                  # N14-N17
    net = Network.from_dict({"conditions": ["a"], "modules": [{"name": "M", "preconditions": ["a"]}],
                             "goals": [{"condition": "a"}]})
    with pytest.raises(ValueError):
        net.add_module({"name": "M", "preconditions": ["a"]})
    with pytest.raises(ValueError):
        net.add_goal("a", "sometimes")
    with pytest.raises(ValueError):
        net.add_goal("zz")
    net.add_condition("b")
    net.add_goal("b")
    with pytest.raises(ValueError, match="still a goal"):
        net.remove_condition("b")


def test_yaml_details(tmp_path):                                 # Y1-Y3, E1
    p = tmp_path / "n.yaml"
    p.write_text("conditions: [a]\nconditions: [b]\nmodules: [{name: M}]\n")
    with pytest.raises(NetworkError, match=r"n.yaml:2: .*duplicate key"):
        Network.from_yaml(p)
    p.write_text("params:\n  prior_strength: 1e1\nconditions: [a]\nmodules: [{name: M}]\n")
    assert Network.from_yaml(p).params.prior_strength == 10.0
    p.write_text("conditions: [a]\nmodules:\n  {name: M}\n")
    with pytest.raises(NetworkError) as info:
        Network.from_yaml(p)
    assert str(info.value).startswith(f"{p}:2: modules: ")
    p.write_bytes(b"conditions: [\xff]\n")
    with pytest.raises(NetworkError) as info:
        Network.from_yaml(p)
    assert str(info.value).startswith(f"{p}: not UTF-8")
