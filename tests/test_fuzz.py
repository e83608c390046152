"""Fuzzed problem files: valid ones of all four domains mutated as a user's typo or a broken
tool would (a value of the wrong type, an extreme or non-finite number, a key missing or
unknown, broken YAML, binary). `smplan validate` and `smplan solve --timeout` must answer each
with a documented exit code and one line, never a traceback or an internal error (35), and
write nothing but the output they were asked for. A few hundred cases here; thousands under
`slow`."""
import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import EXAMPLES

BASES = {name: yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text()) for name in
         ("krang_lever_50kg", "stairs_two_step_window", "ramp_platform", "bridge_gap")}
DOCUMENTED = {0, 10, 12, 23, 31}

# Values a mutation puts somewhere: wrong types, extremes, non-finite numbers (as YAML writes
# them: .inf, .nan), empty things.
ODD = st.one_of(
    st.sampled_from([None, True, "", "x", [], {}, [1, 2], {"a": 1}, 0, -1, 0.0, -0.0,
                     1e-300, 1e300, -1e300, math.inf, -math.inf, math.nan, 2**64, "1e5"]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-2**70, max_value=2**70),
    st.text(max_size=8),
)


def _paths(v, prefix=()):
    """Every key path into a YAML value."""
    yield prefix
    if isinstance(v, dict):
        for k, x in v.items():
            yield from _paths(x, prefix + (k,))
    elif isinstance(v, list):
        for i, x in enumerate(v):
            yield from _paths(x, prefix + (i,))


def _parent(d, path):
    for k in path[:-1]:
        d = d[k]
    return d


@st.composite
def mutated(draw) -> str:
    """A problem file's text: a valid example with one to three mutations."""
    name = draw(st.sampled_from(sorted(BASES)))
    d = yaml.safe_load(yaml.safe_dump(BASES[name]))
    for _ in range(draw(st.integers(1, 3))):
        paths = [p for p in _paths(d) if p]
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        parent = _parent(d, path)
        how = draw(st.sampled_from(["set", "delete", "unknown key"]))
        if how == "set":
            parent[path[-1]] = draw(ODD)
        elif how == "delete":
            del parent[path[-1]]
        elif isinstance(parent, dict):
            parent[draw(st.sampled_from(["sede", "Mass", "pose2", "x_"]))] = draw(ODD)
    return yaml.safe_dump(d, sort_keys=False)


@st.composite
def broken(draw) -> bytes:
    """Text a YAML reader must refuse cleanly: a cut file, stray brackets, tabs, binary."""
    text = yaml.safe_dump(BASES[draw(st.sampled_from(sorted(BASES)))], sort_keys=False)
    kind = draw(st.sampled_from(["cut", "bracket", "tab", "binary", "bytes"]))
    if kind == "cut":
        return text[:draw(st.integers(0, len(text)))].encode()
    if kind == "bracket":
        i = draw(st.integers(0, len(text)))
        return (text[:i] + draw(st.sampled_from(["[", "{", "]", ": :", "&a *b", "!!python/object:os.system"])) + text[i:]).encode()
    if kind == "tab":
        return text.replace("  ", "\t", 1).encode()
    if kind == "binary":
        return b"\x7fELF\x00" + draw(st.binary(max_size=64))
    return draw(st.binary(max_size=200))


def _answer_is_clean(res):
    assert res.exit_code in DOCUMENTED, (res.exit_code, res.stderr[-500:])
    assert "Traceback" not in res.stdout + res.stderr
    if res.exit_code == 31:
        assert len(res.stderr.strip().splitlines()) == 1, res.stderr


def _check(run, tmp_path, data: bytes, command: list[str]):
    p = tmp_path / "p.yaml"
    p.write_bytes(data)
    before = set(tmp_path.iterdir())
    res = run(*command, p)
    _answer_is_clean(res)
    assert set(tmp_path.iterdir()) == before, "nothing written beside the input"


FUZZ = settings(max_examples=250, deadline=None, derandomize=True,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])


@FUZZ
@given(text=mutated())
def test_validate_mutated_problems(run, tmp_path, text):
    _check(run, tmp_path, text.encode(), ["validate"])


@settings(FUZZ, max_examples=80)
@given(data=broken())
def test_validate_broken_files(run, tmp_path, data):
    _check(run, tmp_path, data, ["validate"])


@settings(FUZZ, max_examples=12)
@given(text=mutated())
def test_solve_mutated_problems(run, tmp_path, text):
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    p = tmp_path / "p.yaml"
    p.write_text(text)
    res = run("solve", p, "--timeout", "2", "-q", "-o", out / "plan.json")
    _answer_is_clean(res)
    assert {f.name for f in out.iterdir()} <= {"plan.json"}


@pytest.mark.slow
@settings(FUZZ, max_examples=3000)
@given(text=mutated())
def test_validate_mutated_problems_many(run, tmp_path, text):
    _check(run, tmp_path, text.encode(), ["validate"])
