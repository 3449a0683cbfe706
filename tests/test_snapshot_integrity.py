"""Issue 23, points 2 and 6: a snapshot read checks what it reads (values as decoded, the file's
list of objects, their dtypes and shapes), is bounded before it allocates, never follows a
link; `sphsim info` reads through the same checked reader. Each case below passed every check
before (or broke `info` with a traceback or a hang)."""
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest
from click.testing import CliRunner

from sphsim.cli import main
from sphsim.io import integrity
from sphsim.io.snapshot import SnapshotError, read_snapshot

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def snapshot(tmp_path_factory):
    """The last snapshot of a short N = 1000 collapse run (t = 0.08)."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    try:
        import snapshot_flips
    finally:
        sys.path.pop(0)
    return snapshot_flips.write_snapshot_file(tmp_path_factory.mktemp("integrity") / "run", 1000), snapshot_flips


@pytest.fixture
def copy(snapshot, tmp_path):
    path = tmp_path / "snap.h5"
    path.write_bytes(snapshot[0].read_bytes())
    return path


def info(path):
    result = CliRunner().invoke(main, ["info", str(path)])
    assert "Traceback" not in result.output, result.output
    return result


def refused(path, words):
    """`sphsim info` and read_snapshot both refuse `path` in one line containing `words`."""
    result = info(path)
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"Error: {path}: ") and words in lines[0], result.output
    with pytest.raises(SnapshotError, match=str(path)):
        read_snapshot(path)
    return lines[0]


def replace_dataset(path, name, make):
    """Replace /PartType0/NAME by make(old dataset's values, group) -- attributes untouched."""
    with h5py.File(path, "r+") as f:
        old = f[f"PartType0/{name}"][()]
        del f[f"PartType0/{name}"]
        make(old, f["PartType0"], name)


def test_a_chunk_that_reads_as_its_fill_value_is_refused(copy):
    # What a damaged chunk index reads as: zeros, with Fletcher32 never asked (no chunk read).
    replace_dataset(copy, "Coordinates", lambda old, g, n: g.create_dataset(n, old.shape, old.dtype,
                                                                            fletcher32=True))
    assert not h5py.File(copy)["PartType0/Coordinates"][()].any()
    refused(copy, "/PartType0/Coordinates does not match its checksum")


def test_a_changed_dtype_is_refused_before_its_values_are_read(copy):
    # A damaged datatype message read velocities back as float128 near 1e76.
    replace_dataset(copy, "Velocities", lambda old, g, n: g.create_dataset(n, data=old.astype(np.longdouble)))
    refused(copy, "/PartType0/Velocities is float128 (1000, 3), its contents say float64 (1000, 3)")


def test_a_dataset_added_or_removed_is_refused(copy):
    with h5py.File(copy, "r+") as f:
        del f["PartType0/SoundSpeed"]   # an optional field: used to be read silently as zeros
    refused(copy, "/PartType0/SoundSpeed is missing")


def test_an_extra_group_in_parttype0_is_one_line(copy):
    with h5py.File(copy, "r+") as f:   # used to be an AttributeError traceback in `sphsim info`
        f["PartType0"].create_group("Extra")
    refused(copy, "/PartType0/Extra is not in the file's contents")


@pytest.mark.parametrize("link", ["dangling", "soft", "external"])
def test_links_are_refused_and_never_followed(copy, tmp_path, link):
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f["Masses"] = np.ones(1000)
    with h5py.File(copy, "r+") as f:
        del f["PartType0/Masses"]
        f["PartType0/Masses"] = {"dangling": h5py.SoftLink("/nowhere"), "soft": h5py.SoftLink("/PartType0/Density"),
                                 "external": h5py.ExternalLink(str(other), "/Masses")}[link]
    kind = "an external" if link == "external" else "a soft"
    refused(copy, f"/PartType0/Masses is {kind} link (snapshots hold no links; not followed)")


def test_an_external_link_to_a_fifo_is_refused_at_once(copy, tmp_path):
    fifo = tmp_path / "pipe.h5"
    os.mkfifo(fifo)
    with h5py.File(copy, "r+") as f:   # used to hang `sphsim info` (opening a FIFO blocks)
        f["PartType0/Extra"] = h5py.ExternalLink(str(fifo), "/x")
    result = subprocess.run([sys.executable, "-m", "sphsim.cli", "info", str(copy)], capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 2 and "is an external link" in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and "Traceback" not in result.stderr


def test_a_string_whose_stored_length_was_flipped_is_refused_before_it_allocates(copy):
    """Found by the flip campaign: one flipped byte of a stored string's length made a read
    allocate 4.2 GB before refusing; the lengths are checked against the heap first."""
    data = bytearray(copy.read_bytes())
    heap = data.find(b"GCOL")
    at = data.find(heap.to_bytes(8, "little"), heap + 1)   # the first string pointing into the heap
    data[at - 1] ^= 0xFF   # the length's top byte: ~4.3e9
    copy.write_bytes(bytes(data))
    assert "heap object holds" in refused(copy, "a stored string claims")


def test_a_fifo_named_as_the_snapshot_is_refused_without_opening_it(tmp_path):
    fifo = tmp_path / "snap.h5"
    os.mkfifo(fifo)
    result = info(fifo)   # the CLI's path check (sphsim.scene.bounds) refuses it before the reader would
    assert result.exit_code == 2 and "not a regular file" in result.output, result.output
    assert result.output.count("\n") == 1
    with pytest.raises(SnapshotError, match="not a regular file"):   # the library's reader, on its own
        read_snapshot(fifo)


def test_an_attribute_larger_than_a_snapshot_holds_is_refused_before_it_is_read(copy, monkeypatch):
    monkeypatch.setattr(integrity, "MAX_ATTRIBUTE_BYTES", 4096)   # HDF5 keeps 64 KiB in a header
    with h5py.File(copy, "r+") as f:
        f["Parameters"].attrs["notes"] = np.zeros(4096 // 8 + 1)
    read, getitem = [], h5py.AttributeManager.__getitem__
    monkeypatch.setattr(h5py.AttributeManager, "__getitem__",
                        lambda self, name: read.append(name) or getitem(self, name))
    with pytest.raises(SnapshotError, match="attribute 'notes' of /Parameters is larger than a snapshot's"):
        read_snapshot(copy)
    assert "notes" not in read


def test_a_dataset_that_would_decode_past_the_file_size_is_refused_before_reading(copy):
    with h5py.File(copy, "r+") as f:   # declared huge, never written: reads as fill value
        del f["PartType0/Masses"]
        f["PartType0"].create_dataset("Masses", (10**9,), "f8", chunks=(1024,))
        del f["Header"].attrs[integrity.CONTENTS_ATTR]   # as a file from before the contents
        f["Header"].attrs[integrity.DIGEST_ATTR] = integrity.attributes_digest(f)
    refused(copy, "/PartType0/Masses would decode to 8e+09 bytes")


def test_a_file_from_before_value_digests_still_reads_and_info_says_how_it_was_checked(copy, snapshot):
    with h5py.File(copy, "r+") as f:
        del f["Header"].attrs[integrity.CONTENTS_ATTR]
        f["Header"].attrs[integrity.DIGEST_ATTR] = integrity.attributes_digest(f)
    _, flips = snapshot
    assert flips.same(read_snapshot(copy), read_snapshot(snapshot[0]))
    result = info(copy)
    assert result.exit_code == 0, result.output
    assert "integrity:  checksums verified (stored bytes and attributes only: written before value " \
           "digests); physically valid" in result.output


def test_info_leaves_out_the_parameters_of_effects_the_scene_does_not_use(snapshot):
    result = info(snapshot[0])
    assert result.exit_code == 0 and "integrity:  checksums verified; physically valid" in result.output
    assert "viscosity.alpha" not in result.output and "variable_h.tolerance" not in result.output
    assert "gravity.G" not in result.output   # self_gravity's section is named gravity
    assert "damping.nu = " in result.output and "toy_gravity.lambda = " in result.output
    assert ("(not shown: conductivity, energy, gravity, variable_h, viscosity, viscosity_switch: effects this "
            "scene does not use)") in result.output


def test_every_metadata_byte_flipped_is_refused_or_reads_the_same(snapshot, tmp_path):
    """A fixed-seed sample of benchmarks/snapshot_flips.py (which flips every metadata byte)."""
    path, flips = snapshot
    offsets = flips.metadata_offsets(path)
    sample = np.random.default_rng(23).choice(offsets, 120, replace=False)
    counts = flips.campaign(path, sample, tmp_path)
    assert counts["errors"] == [] and counts["wrong"] == [], counts
    assert counts["refused"] > 0 and counts["flipped"] == 120
    assert counts["peak_bytes"] <= 10 * counts["size"], counts


# -- hand-made files -------------------------------------------------------------------------------

def hand_made(path, rng, fifo):
    """A random HDF5 file that looks more or less like a snapshot: groups, datasets and
    attributes of any kind, links soft, external and dangling, in any place."""
    n = int(rng.choice([0, 1, 5, 40]))
    fields = ["Coordinates", "Velocities", "Accelerations", "Masses", "Density", "Pressure",
              "SmoothingLength", "InternalEnergy", "ParticleIDs", "SoundSpeed", "KernelH"]
    values = [lambda: np.ones((n, 3)), lambda: np.ones(n), lambda: np.arange(n), lambda: np.array(b"text"),
              lambda: np.ones((n, 3), np.float16), lambda: np.array([(1, 2.0)], dtype="i4,f8"),
              lambda: np.full(n, np.nan), lambda: np.ones(2 * n + 1), lambda: np.array(1.5),
              lambda: np.array(["a", "bc"], dtype=h5py.string_dtype())]
    links = [lambda: h5py.SoftLink("/nowhere"), lambda: h5py.ExternalLink(str(fifo), "/x"),
             lambda: h5py.ExternalLink("missing.h5", "/x"), lambda: h5py.SoftLink("/Header")]
    with h5py.File(path, "w") as f:
        for group in ("Header", "PartType0", "Parameters"):
            if rng.random() < 0.1:
                continue
            where = f.create_group(group) if rng.random() > 0.05 else f.create_dataset(group, data=1)
            if isinstance(where, h5py.Dataset):
                continue
            for key in ("Time", "Dimension", "Step", "KernelSupportRadius", "effects", "kernel.kind"):
                if rng.random() < 0.6:
                    where.attrs[key] = values[int(rng.integers(len(values)))]() if rng.random() < 0.3 else \
                        [0.5, 2, 3, 2.0, np.array(["pressure"], dtype=h5py.string_dtype()), "cubic_spline"][
                            ("Time", "Dimension", "Step", "KernelSupportRadius", "effects", "kernel.kind").index(key)]
        gas = f.get("PartType0")
        if isinstance(gas, h5py.Group):
            for name in fields:
                roll = rng.random()
                if roll < 0.1:
                    continue
                if roll < 0.2:
                    gas[name] = links[int(rng.integers(len(links)))]()
                elif roll < 0.25:
                    gas.create_group(name)
                elif roll < 0.45:
                    gas[name] = values[int(rng.integers(len(values)))]()
                else:
                    gas[name] = np.ones((n, 3)) if name in fields[:3] else np.arange(1, n + 1, dtype=float)
            if rng.random() < 0.2:
                gas[str(rng.integers(1000))] = links[int(rng.integers(len(links)))]()


def test_hand_made_files_are_read_or_refused_in_one_line(tmp_path):
    """100 hand-made files (fixed seed): `sphsim info` exits 0, or 2 with one line; never a
    traceback, never a hang on the FIFO some of them link to."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    rng = np.random.default_rng(2023)
    codes = []
    for k in range(100):
        path = tmp_path / f"hand_{k}.h5"
        hand_made(path, rng, fifo)
        result = info(path)
        assert result.exit_code in (0, 2), (k, result.output)
        if result.exit_code:
            assert len(result.output.strip().splitlines()) == 1, (k, result.output)
        codes.append(result.exit_code)
    assert 2 in codes
