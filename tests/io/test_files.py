"""A user's files (cmlarm.io.files): JSON and TOML read within limits with errors naming the file and the key, and
outputs checked before the work and never a device replaced by a file."""

import os
import stat

import pytest

from cmlarm.io import files


def write(tmp_path, name, data):
    p = tmp_path / name
    (p.write_bytes if isinstance(data, bytes) else p.write_text)(data)
    return str(p)


def test_json_within_the_limits_is_read(tmp_path):
    assert files.read_json(write(tmp_path, "a.json", '{"a": [1, 2.5, {"b": null}]}'), "scene") == {"a": [1, 2.5, {"b": None}]}


@pytest.mark.parametrize("text, match", [
    ("[" * 100_000, "nests lists and objects more than 32 deep"),
    ("[" * 40 + "]" * 40, r"\[0\]\[0\].* nests lists and objects more than 32 deep"),
    ('{"segments": [{"length": ' + "9" * 400 + "}]}", r"segments\[0\]\.length is an integer of 400 digits"),
    ('{"link_radius": ' + "9" * 5000 + "}", "digits"),
    ("{", "is not JSON"),
    ('{"link_radius": 0.1, "obstacles": [{"type": "circle", "radius": 1, "radius": 2}]}', "the key 'radius' is given twice"),
])
def test_json_beyond_the_limits_names_the_file_and_the_key(tmp_path, text, match):
    path = write(tmp_path, "s.json", text)
    with pytest.raises(ValueError, match=f"^scene: {path}.*{match}"):
        files.read_json(path, "scene")


def test_files_that_are_no_text_or_too_large_are_refused(tmp_path):
    bad = write(tmp_path, "bad.json", b'{"a": "\xff"}')
    with pytest.raises(ValueError, match=f"^spec: {bad} is not UTF-8 text"):
        files.read_json(bad, "spec")
    with pytest.raises(ValueError, match=f"^spec: cannot read {tmp_path}: Is a directory"):
        files.read_json(str(tmp_path), "spec")
    with pytest.raises(ValueError, match="^spec: cannot read /no/such.json"):
        files.read_json("/no/such.json", "spec")
    big = write(tmp_path, "big.json", "[" + " " * files.MAX_BYTES + "]")
    with pytest.raises(ValueError, match="larger than 16 MiB"):
        files.read_json(big, "spec")
    with pytest.raises(ValueError, match="^spec: /dev/zero is larger than 16 MiB"):
        files.read_json("/dev/zero", "spec")


def test_toml_beyond_the_limits(tmp_path):
    assert files.read_toml(write(tmp_path, "a.toml", "a = [1, 2]\n[b]\nc = 'x'\n"), "sweep") == {"a": [1, 2], "b": {"c": "x"}}
    deep = write(tmp_path, "d.toml", "a = " + "[" * 5000 + "]" * 5000)
    with pytest.raises(ValueError, match=f"^sweep: {deep} nests arrays and tables more than 32 deep"):
        files.read_toml(deep, "sweep")
    huge = write(tmp_path, "h.toml", "[grid]\nseed = " + "9" * 400 + "\n")
    with pytest.raises(ValueError, match=r"grid\.seed is an integer of 400 digits"):
        files.read_toml(huge, "sweep")
    with pytest.raises(ValueError, match="is not TOML"):
        files.read_toml(write(tmp_path, "n.toml", "a = "), "sweep")
    with pytest.raises(ValueError, match="is not UTF-8 text"):
        files.read_toml(write(tmp_path, "u.toml", b'a = "\xff"'), "sweep")


def test_check_output_before_the_work(tmp_path):
    src = write(tmp_path, "in.csv", "x,y\n")
    out = str(tmp_path / "out.jsonl")
    files.check_output(out, "out")
    with pytest.raises(ValueError, match="^out: .* is a folder"):
        files.check_output(str(tmp_path), "out", force=True)
    with pytest.raises(ValueError, match="^plot: the folder of .* does not exist"):
        files.check_output(str(tmp_path / "no" / "p.png"), "plot", exists_ok=True)
    with pytest.raises(ValueError, match="^out: .* is the input file"):
        files.check_output(src, "out", force=True, inputs=[None, src])
    with pytest.raises(ValueError, match="exists; use --force"):
        files.check_output(src, "out")
    files.check_output(src, "plot", exists_ok=True)
    files.check_output("/dev/null", "out")  # a device is written in place, never replaced


def test_open_output_whole_replaces_only_when_done(tmp_path):
    out = str(tmp_path / "w.jsonl")
    with files.open_output(out, "out", whole=True) as fh:
        fh.write("a\n")
        assert not os.path.exists(out)
    assert open(out).read() == "a\n"
    with pytest.raises(KeyboardInterrupt):
        with files.open_output(out, "out", force=True, whole=True) as fh:
            fh.write("b\n")
            raise KeyboardInterrupt
    assert open(out).read() == "a\n" and os.listdir(tmp_path) == ["w.jsonl"]


def test_open_output_writes_a_device_in_place_and_names_a_write_error():
    with files.open_output("/dev/null", "out", whole=True) as fh:
        fh.write("x\n")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    with pytest.raises(ValueError, match="^out: cannot write /dev/full: No space left on device"):
        with files.open_output("/dev/full", "out", force=True, whole=True) as fh:
            fh.write("x" * 100_000)
    assert stat.S_ISCHR(os.stat("/dev/full").st_mode)


def test_open_output_in_place_keeps_finished_lines(tmp_path):
    out = str(tmp_path / "b.jsonl")
    with pytest.raises(KeyboardInterrupt):
        with files.open_output(out, "out") as fh:
            fh.write("done\n")
            fh.flush()
            raise KeyboardInterrupt
    assert open(out).read() == "done\n"
    with pytest.raises(ValueError, match="^out: cannot write"):
        with files.open_output(out, "out"):  # exists, and no force: "x" mode
            pass


def test_a_pipe_nobody_writes_is_read_as_empty_not_waited_on(tmp_path):
    fifo = str(tmp_path / "f.json")
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match="^scene: .* is not JSON"):
        files.read_json(fifo, "scene")
