"""Property-based robustness: mutated valid cases (wrong types, NaN and inf, huge and zero sizes,
missing and extra keys) either load and build, or raise CaseError — never anything else."""
import copy
import math
from icepd.case.toml import tomllib

from hypothesis import HealthCheck, given, settings, strategies as st

from conftest import SMALL
from icepd.case import from_dict
from icepd.errors import CaseError
from icepd.model import build, survey

BASE = tomllib.loads(SMALL)

VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(-10**12, 10**12),
    st.sampled_from([0.0, -0.0, -1.0, 1e-300, 1e300, math.nan, math.inf, -math.inf, 0.5, 3.015, 1e-3]),
    st.text(max_size=8), st.lists(st.floats(allow_nan=True, allow_infinity=True), max_size=4),
    st.dictionaries(st.sampled_from(["box", "sphere", "x", "min", "duration"]), st.integers(-3, 3), max_size=2),
)


def paths(d, prefix=()):
    """Every (path) to a value in nested dicts and lists."""
    out = []
    if isinstance(d, dict):
        for k, v in d.items():
            out.append(prefix + (k,))
            out += paths(v, prefix + (k,))
    elif isinstance(d, list):
        for i, v in enumerate(d):
            out.append(prefix + (i,))
            out += paths(v, prefix + (i,))
    return out


ALL = paths(BASE)


def mutate(case, path, op, value, key):
    d = case
    for p in path[:-1]:
        d = d[p]
    last = path[-1]
    if op == "set":
        d[last] = value
    elif op == "delete":
        if isinstance(d, dict):
            del d[last]
        else:
            d.pop(last)
    elif op == "extra" and isinstance(d, dict):
        d[key] = value
    elif op == "scale" and isinstance(d[last], (int, float)) and not isinstance(d[last], bool):
        d[last] = d[last] * value if isinstance(value, (int, float)) and not isinstance(value, bool) else d[last]


def mutated(mutations):
    """BASE with the mutations applied, or None if a path vanished under an earlier mutation."""
    case = copy.deepcopy(BASE)
    for path, op, value, key in mutations:
        try:
            mutate(case, path, op, value, key)
        except (KeyError, IndexError, TypeError, AttributeError):
            return None
    return case


MUTATION = st.tuples(st.sampled_from(ALL), st.sampled_from(["set", "delete", "extra", "scale"]), VALUES,
                     st.sampled_from(["bogus", "end", "min", "radius"]))


@settings(max_examples=2000, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(MUTATION, min_size=1, max_size=3))
def test_mutated_cases_fail_cleanly(mutations):
    case = mutated(mutations)
    if case is None:
        return
    try:
        c = from_dict(case)
        survey(c)  # sizes, lattice, stable dt: everything `icepd check` does, without building bonds
    except CaseError as e:
        msg = str(e)
        assert "\n" not in msg and msg.startswith("<case>: ")


@settings(max_examples=60, deadline=None, derandomize=True, database=None)
@given(st.lists(MUTATION, min_size=1, max_size=2))
def test_mutated_cases_build(mutations):
    """A smaller sample goes through the full model build (bonds, regions, dt)."""
    case = mutated(mutations)
    if case is None:
        return
    try:
        build(from_dict(case))
    except CaseError:
        pass
