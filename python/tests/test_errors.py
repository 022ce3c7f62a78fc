"""Every error path: the command line's messages as Python exceptions."""

from __future__ import annotations

import pytest

import whiplash



def test_an_invalid_model_file_raises_model_error_with_diagnostics(repo, tmp_path, cli):
    path = tmp_path / "bad.yaml"
    good = (repo / "model-spec/models/four-segment.yaml").read_text()
    bad = good.replace("mass: 8.14 kg", "mass: -8.14 kg").replace("length: 3.75 cm", "length: 3.75 kg")
    assert bad != good
    path.write_text(bad)
    with pytest.raises(whiplash.ModelError) as caught:
        whiplash.check(path)
    diagnostics = caught.value.diagnostics
    assert diagnostics, "no diagnostics"
    for d in diagnostics:
        assert d.file == str(path)
        assert d.line >= 1 and d.column >= 1
        assert isinstance(d.path, str) and d.message
    # the same problems, in the same words, as `whiplash check` prints
    printed = cli("check", str(path), check=False).stderr.splitlines()
    assert [str(d) for d in diagnostics] == printed[: len(diagnostics)]
    assert len(diagnostics) >= 2
    assert any(d.path == "links[0].mass" for d in diagnostics), diagnostics
    with pytest.raises(whiplash.ModelError) as again:
        whiplash.simulate(path)
    assert str(again.value).startswith(f"loading {path}: ")
    assert [str(d) for d in again.value.diagnostics] == [str(d) for d in diagnostics]


def test_an_unknown_model_is_a_model_error():
    with pytest.raises(whiplash.ModelError, match=r"no compiled model named `seven-segment` \(compiled: "):
        whiplash.simulate("seven-segment")
    with pytest.raises(whiplash.ModelError):
        whiplash.params("seven-segment")


def test_a_missing_file_is_an_os_error():
    with pytest.raises(OSError, match="loading no/such/model.yaml: cannot read no/such/model.yaml"):
        whiplash.simulate("no/such/model.yaml")


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"delta_v": "20"}, "delta_v: `20` has no unit, expected a speed (m/s)"),
        ({"backset": "8kg"}, "backset: `8kg` is a mass (kg), expected a length (m)"),
        ({"pulse_duration": "100 fortnights"}, "pulse_duration: unknown unit `fortnights`"),
        ({"backset": "-2cm"}, "applying the scenario: `backset` = -0.02 m: the head would start inside the head restraint"),
        ({"awareness": 0}, "applying the scenario: `awareness` = 0: must be positive"),
        ({"awareness": [1]}, "awareness: invalid type: sequence, expected a quantity"),
        ({"set": {"links.femur.mass": "1kg"}}, "set links.femur.mass=1kg: no parameter `links.femur.mass` (see `whiplash params four-segment`)"),
        ({"set": ["links.thoracic.mass"]}, "set links.thoracic.mass: expected PATH=VALUE"),
        ({"set": ["links.thoracic.mass=8"]}, "set links.thoracic.mass=8: `8` has no unit, expected a mass (kg)"),
        ({"solver": "rk4"}, "solver: "),
        ({"rtol": -1.0}, "rtol: must be a positive number"),
        ({"cfc": {"all": 7}}, "cfc: all=7: unknown channel frequency class `7`"),
        ({"cfc": {"no_such_channel": 60}}, "no_such_channel"),
    ],
)
def test_a_bad_value_is_a_value_error_naming_the_field(kwargs, message):
    with pytest.raises(ValueError) as caught:
        whiplash.simulate(**kwargs)
    assert message in str(caught.value)
    assert not isinstance(caught.value, whiplash.ModelError)


def as_flags(message: str) -> str:
    """`message` with its keys named as the command line's flags, where messages name a key:
    at their start, after a context's `: ` and after `with `."""
    import re

    flags = {"set": "--set", "pulse": "--pulse", "t1_motion": "--t1-motion", "delta_v": "--delta-v"}
    return re.sub(
        r"(^|: |with )(set|pulse|t1_motion|delta_v)\b",
        lambda m: m.group(1) + flags[m.group(2)],
        message,
    )


def test_the_messages_are_the_command_lines_naming_flags_for_keywords(cli):
    for flags, kwargs in [
        (["--set", "links.femur.mass=1kg"], {"set": ["links.femur.mass=1kg"]}),
        (["--backset=-2cm"], {"backset": "-2cm"}),
        (["--model", "seven-segment"], {"model": "seven-segment"}),
    ]:
        stderr = cli("simulate", *flags, check=False).stderr.strip()
        kwargs = dict(kwargs)
        with pytest.raises(ValueError) as caught:
            whiplash.simulate(kwargs.pop("model", "four-segment"), **kwargs)
        assert stderr == f"error: {as_flags(str(caught.value))}"
        assert "--" not in str(caught.value)


def test_a_bad_t1_motion_is_a_value_error_with_the_command_lines_words(tmp_path, cli):
    motion = tmp_path / "m.csv"
    motion.write_text("t [ms],ax [g],az [g],ry [deg]\n0,0,0,0\n50,-15,1,30\n100,0,0,60\n")
    out = tmp_path / "out"
    cases = [
        ({"t1_motion": f"{motion}:ax,az,nope"}, ["--t1-motion", f"{motion}:ax,az,nope"]),
        ({"t1_motion": f"{motion}:ry,az,ry"}, ["--t1-motion", f"{motion}:ry,az,ry"]),
        (
            {"t1_motion": f"{motion}:ax,az,ry", "pulse": f"{motion}:ax"},
            ["--t1-motion", f"{motion}:ax,az,ry", "--pulse", f"{motion}:ax"],
        ),
        (
            {"t1_motion": f"{motion}:ax,az,ry", "delta_v": "10 km/h"},
            ["--t1-motion", f"{motion}:ax,az,ry", "--delta-v", "10km/h"],
        ),
    ]
    for kwargs, flags in cases:
        with pytest.raises(ValueError) as caught:
            whiplash.simulate(out=out, **kwargs)
        stderr = cli("simulate", *flags, "--out", str(out), check=False).stderr.strip()
        assert stderr == f"error: {as_flags(str(caught.value))}"
        assert "--" not in str(caught.value)
        assert str(motion) in str(caught.value)
        assert not out.exists()
    run = whiplash.simulate(t1_motion=f"{motion}:ax,az,ry")
    assert run.summary["scenario"]["duration"] == 0.1


def test_a_bad_sweep_axis_is_a_value_error():
    with pytest.raises(ValueError, match="^vary no_such_thing=1,2: unknown name"):
        whiplash.sweep({"no_such_thing": "1,2"})
    with pytest.raises(ValueError, match="threads"):
        whiplash.sweep({"awareness": "1,2"}, threads=0)


def test_a_bad_sensitivity_method_or_range_is_a_value_error():
    with pytest.raises(ValueError, match="method"):
        whiplash.sensitivity({"backset": "2cm:12cm"}, method="local-ish", samples=4)
    with pytest.raises(ValueError, match="^vary backset=2cm: "):
        whiplash.sensitivity({"backset": "2cm"}, samples=4)


def test_a_free_parameter_that_is_no_property_of_the_model_is_a_value_error(tmp_path):
    # refused before the reference is read
    for path in ("scenario.sample_rate", "scenario.duration"):
        with pytest.raises(ValueError) as caught:
            whiplash.fit(tmp_path / "none.csv", ["phi_oc"], [path])
        assert str(caught.value) == (
            f"free {path}: it sets the sample grid, not the model, so it cannot be fitted"
        )


def test_a_bad_local_sensitivity_parameter_is_a_value_error():
    with pytest.raises(ValueError, match="no such parameter"):
        whiplash.sensitivity(params=["links.neck.mass"])
    with pytest.raises(ValueError, match="not differentiable: it is a flag"):
        whiplash.sensitivity(params=["head_restraint.enabled"])
    with pytest.raises(ValueError, match='samples belongs to the global study: add method="global"'):
        whiplash.sensitivity(params=["gravity"], samples=4)


def test_a_pulse_warning_is_a_user_warning_with_the_command_lines_words(tmp_path, cli):
    # the default half-sine every 0.1 ms, its times in ms under a header without a unit
    import math

    delta_v, duration = 20 / 3.6, 0.1
    lines = ["t,sled [m/s^2]"]
    for k in range(1501):
        t = k * 1e-4
        a = math.pi * delta_v / (2 * duration) * math.sin(math.pi * t / duration) if t <= duration else 0.0
        lines.append(f"{t * 1e3!r},{a!r}")
    pulse = tmp_path / "ms.csv"
    pulse.write_text("\n".join(lines) + "\n")
    with pytest.warns(UserWarning) as record:
        whiplash.simulate(pulse=str(pulse))
    messages = [str(w.message) for w in record if issubclass(w.category, UserWarning)]
    assert "in ms" in messages[0], messages
    stderr = cli("simulate", "--pulse", str(pulse)).stderr.splitlines()
    # the command line's words, the key named as its keyword
    assert [as_flags(m) for m in messages] == [
        line[len("warning: "):] for line in stderr if line.startswith("warning: ")
    ]
    assert all(m.startswith(f"pulse {pulse}: ") for m in messages), messages
    # raised at the caller's line, not inside the package
    assert all(w.filename == __file__ for w in record), [w.filename for w in record]
    with pytest.raises(ValueError, match='params belongs to the local sensitivities, not to method="global"'):
        whiplash.sensitivity({"backset": "2cm:12cm"}, params=["gravity"], samples=4)
    with pytest.raises(ValueError, match='method="global" needs samples'):
        whiplash.sensitivity({"backset": "2cm:12cm"})
    with pytest.raises(ValueError, match="delta_v cannot be used with from_dir"):
        whiplash.sensitivity(method="global", from_dir=".", delta_v="15 km/h")
