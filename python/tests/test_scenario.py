"""The scenario's keywords are the library's one definition of them: the stub types exactly
those, every function takes them, and no message names a command-line flag."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import whiplash
from whiplash import _whiplash

STUB = Path(whiplash.__file__).with_name("_whiplash.pyi")

KINDS = {
    "text": "str",
    "quantity": "Union[str, float]",
    "switch": "bool",
    "assignments": "Union[Mapping[str, Union[str, float]], Sequence[str]]",
}


def stub_scenario():
    """The `Scenario` TypedDict of the stub: each key and its annotation, in order."""
    tree = ast.parse(STUB.read_text())
    (scenario,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Scenario"]
    return [
        (node.target.id, ast.unparse(node.annotation))
        for node in scenario.body
        if isinstance(node, ast.AnnAssign)
    ]


def test_the_stub_types_the_librarys_keys():
    keys = [(name, kind) for name, kind, _ in _whiplash.SCENARIO_KEYS if name != "model"]
    stub = stub_scenario()
    assert [name for name, _ in stub] == [name for name, _ in keys]
    for (name, annotation), (_, kind) in zip(stub, keys):
        if kind == "choice":
            assert annotation.startswith("Literal["), name
        else:
            assert annotation == KINDS[kind], name
    assert whiplash.SCENARIO_KEYS[0] == "model"


def test_every_command_documents_and_takes_the_keys():
    for function in (whiplash.simulate, whiplash.sweep, whiplash.compare, whiplash.fit,
                     whiplash.sensitivity, whiplash.report):
        for name, _, _ in _whiplash.SCENARIO_KEYS[1:]:
            assert f"        {name} (" in function.__doc__, (function.__name__, name)
    with pytest.raises(TypeError, match="simulate\\(\\) got an unexpected keyword argument 'dleta_v'"):
        whiplash.simulate(dleta_v="10 km/h")


def test_passive_muscles_run_as_active_ones_until_a_model_has_muscles():
    active = whiplash.simulate(muscles="active")
    passive = whiplash.simulate(muscles="passive")
    assert active.channels.keys() == passive.channels.keys()
    for name, values in active.channels.items():
        assert values.tobytes() == passive.channels[name].tobytes(), name
    with pytest.raises(ValueError, match=r"^muscles: unknown muscle state `dead` \(expected active or passive\)$"):
        whiplash.simulate(muscles="dead")


BAD = [
    (whiplash.simulate, {"set": {"links.femur.mass": "1kg"}}),
    (whiplash.simulate, {"set": ["links.thoracic.mass"]}),
    (whiplash.simulate, {"pulse": "no/such.csv:x"}),
    (whiplash.simulate, {"t1_motion": "no/such.csv"}),
    (whiplash.simulate, {"rtol": -1.0}),
    (whiplash.simulate, {"cfc": {"all": 7}}),
    (whiplash.simulate, {"muscles": "dead"}),
    (whiplash.simulate, {"iso_mme": True}),
    (whiplash.sweep, {"vary": {"no_such_thing": "1,2"}}),
    (whiplash.sweep, {"vary": {"awareness": "1,2"}, "threads": 0}),
    (whiplash.sweep, {"vary": {"awareness": "1,2"}, "shard": "0/2"}),
    (whiplash.sweep, {"vary": {"awareness": "1,2"}, "format": "parquet"}),
    (whiplash.sensitivity, {"vary": {"backset": "2cm"}, "samples": 4}),
    (whiplash.sensitivity, {"params": ["links.neck.mass"]}),
    (whiplash.sensitivity, {"params": ["gravity"], "samples": 4}),
    (whiplash.sensitivity, {"params": ["gravity", "gravity"]}),
    (whiplash.sensitivity, {"method": "global"}),
    (whiplash.fit, {"reference": "none.csv", "channels": ["phi_oc"], "free": ["scenario.sample_rate"]}),
    (whiplash.fit, {"reference": "none.csv", "channels": ["phi_oc"], "free": []}),
    (whiplash.fit, {"channels": ["phi_oc"], "free": ["gravity"]}),
    (whiplash.compare, {"reference": "none.csv", "channels": ["phi_oc"], "run": "nowhere", "delta_v": "10 km/h"}),
]


@pytest.mark.parametrize("function,kwargs", BAD, ids=[f"{f.__name__}-{sorted(k)}" for f, k in BAD])
def test_no_message_names_a_flag(function, kwargs, tmp_path):
    with pytest.raises(Exception) as caught:
        function(**kwargs)
    assert "--" not in str(caught.value), str(caught.value)


def test_a_t1_motion_refuses_a_pulse_setting_by_its_keyword(tmp_path):
    motion = tmp_path / "m.csv"
    motion.write_text("t [ms],ax [g],az [g],ry [deg]\n0,0,0,0\n50,-15,1,30\n100,0,0,60\n")
    for kwargs, key in [
        ({"delta_v": "10 km/h"}, "delta_v"),
        ({"set": {"pulse.half_sine.duration": "90 ms"}}, "set pulse.half_sine.duration=90 ms"),
    ]:
        with pytest.raises(ValueError) as caught:
            whiplash.simulate(t1_motion=f"{motion}:ax,az,ry", **kwargs)
        assert str(caught.value).startswith(f"{key} cannot be used with a T1 motion"), str(caught.value)
    with pytest.raises(ValueError) as caught:
        whiplash.sweep({"delta_v": "10km/h,20km/h"}, t1_motion=f"{motion}:ax,az,ry")
    assert str(caught.value).startswith("vary delta_v=10km/h,20km/h cannot be used"), str(caught.value)
