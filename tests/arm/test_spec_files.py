"""Spec files (issue 18): `presets NAME --json` prints what --spec takes as it is; a spec is checked against
its schema (errors name the key and the file); every field is honoured or refused; --d and --seed given win
over the file's, their defaults do not."""

import json

import pytest

import cmlarm
from cmlarm import cli
from cmlarm.arm.spec import PRESET_NAMES, SpecError, check_record, spec_from_record, spec_record


@pytest.mark.parametrize("name", ["paper", "constrained", "ring5"])
def test_presets_name_json_is_a_spec_file_as_it_is(name, tmp_path, capsys):
    assert cli.main(["presets", name, "--json"]) == 0
    text = capsys.readouterr().out
    spec = tmp_path / "arm.json"
    spec.write_text(text)
    assert cli.main(["reach", "1.2", "0.9", "--spec", str(spec), "--json"]) in (0, 1)
    rec = json.loads(capsys.readouterr().out)
    assert rec["preset"] == name and rec["settings"]["arm"] == {**json.loads(text), "lengths": rec["lengths"]}


def test_a_segment_length_edited_in_the_presets_file_is_used(tmp_path, capsys):
    assert cli.main(["presets", "paper", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert "lengths" not in record
    record["segments"][0]["length"] = 2.0
    spec = tmp_path / "edited.json"
    spec.write_text(json.dumps(record))
    assert cli.main(["reach", "1.2", "0.9", "--spec", str(spec), "--json"]) in (0, 1)
    assert json.loads(capsys.readouterr().out)["lengths"] == [2.0, 1.0, 1.0]


def test_every_preset_record_round_trips():
    for name in PRESET_NAMES:
        rec = json.loads(json.dumps(cmlarm.preset_record(name)))
        assert spec_record(spec_from_record(rec)) == rec


def test_presets_text_shows_lengths_and_ranges(capsys):
    assert cli.main(["presets"]) == 0
    out = capsys.readouterr().out
    assert "length 0.5" in out and "r=" not in out and "(270.0 .. 450.0 deg)" in out and "ring<N>" in out
    assert cli.main(["presets", "octopus"]) == 2
    assert "preset:" in capsys.readouterr().err


def _spec(tmp_path, record, name="my_arm.json"):
    path = tmp_path / name
    path.write_text(json.dumps(record))
    return str(path)


def _error(tmp_path, capsys, record, *options):
    path = _spec(tmp_path, record)
    assert cli.main(["reach", "1.2", "0.9", "--spec", path, *options]) == 2
    return capsys.readouterr().err


SEG = {"length": 1.0, "states": 19}


@pytest.mark.parametrize("record, words", [
    ([{"segments": [SEG]}] * 3, "holds a list of 3 values; a spec is one object"),
    ({"segments": [{"lenght": 0.5, "states": 19}]}, "segments[0].lenght: is not a key of a segment; did you mean 'length'?"),
    ({"segments": [SEG], "sede": 5}, "sede: is not a key of a spec; did you mean 'seed'?"),
    ({"segments": [{"states": "19"}]}, "segments[0].states: is '19' (a string); must be an integer"),
    ({"segments": [{"states": 19.5}]}, "segments[0].states: is 19.5"),
    ({"segments": [{"states": 1}]}, "segments[0].states: is 1"),
    ({"segments": [{"length": -1, "states": 19}]}, "segments[0].length: is -1; must be > 0"),
    ({"segments": [{"states": 19, "graph": "tree"}]}, "segments[0].graph: is 'tree'"),
    ({"segments": [{"states": 19, "span_rad": 1.0}]}, "a ring spans 2 pi"),
    ({"segments": [{"states": 19, "graph": "linear", "span_rad": 9}]}, "segments[0].span_rad: is 9"),
    ({"segments": [SEG], "d": "2048"}, "d: is '2048' (a string)"),
    ({"segments": [SEG], "d": 0}, "d: is 0"),
    ({"segments": [SEG], "seed": -1}, "seed: is -1"),
    ({"segments": [SEG], "bandwidth": 0}, "bandwidth: is 0"),
    ({"segments": [SEG], "constrained": "yes"}, "constrained: is 'yes'"),
    ({"segments": [SEG], "lengths": [2.0]}, "lengths: is [2.0]; must be the segments' lengths"),
    ({"segments": [SEG] * 13}, "segments: has 13 segments"),
    ({"segment": [SEG]}, "segment: is not a key of a spec; did you mean 'segments'?"),
    ({"segments": [{"length": 1}]}, "segments[0].states: is missing"),
])
def test_a_bad_spec_names_the_key_and_the_file(record, words, tmp_path, capsys):
    err = _error(tmp_path, capsys, record)
    assert "my_arm.json" in err and words in err, err


def test_unreadable_spec_files_are_named(tmp_path, capsys):
    assert cli.main(["reach", "1", "1", "--spec", str(tmp_path / "nofile.json")]) == 2
    assert "spec: cannot read" in capsys.readouterr().err
    (tmp_path / "bad.json").write_text("{not json")
    assert cli.main(["reach", "1", "1", "--spec", str(tmp_path / "bad.json")]) == 2
    assert "spec: " in capsys.readouterr().err


def test_spec_and_preset_together_are_refused(tmp_path, capsys):
    err = _error(tmp_path, capsys, {"segments": [SEG, SEG]}, "--preset", "constrained")
    assert "either --preset NAME or --spec FILE.json, not both" in err


def test_the_files_d_and_seed_are_honoured_and_explicit_options_win(tmp_path, capsys):
    path = _spec(tmp_path, {"name": "two", "d": 2048, "seed": 5, "segments": [{"length": 1.5, "states": 31}, SEG]})
    assert cli.main(["reach", "1.2", "1.4", "--spec", path, "--json"]) in (0, 1)
    rec = json.loads(capsys.readouterr().out)
    assert (rec["settings"]["arm"]["d"], rec["settings"]["arm"]["seed"], rec["seed"]) == (2048, 5, 5)
    assert rec["settings"]["factorize"]["seed"] == 5 and rec["lengths"] == [1.5, 1.0]
    assert cli.main(["reach", "1.2", "1.4", "--spec", path, "--json", "--d", "512", "--seed", "3"]) in (0, 1)
    rec = json.loads(capsys.readouterr().out)
    assert (rec["settings"]["arm"]["d"], rec["settings"]["arm"]["seed"], rec["seed"]) == (512, 3, 3)


def test_python_callers_get_the_same_checks():
    with pytest.raises(SpecError, match="segments\\[0\\].lenght"):
        spec_from_record({"segments": [{"lenght": 1, "states": 19}]})
    with pytest.raises(ValueError, match="spec: arm.json: d:"):
        check_record({"segments": [SEG], "d": True}, "arm.json")
