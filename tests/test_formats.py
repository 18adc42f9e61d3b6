"""The fast OBJ, OFF and PLY readers and writers agree with meshio.

Every corpus file is read twice, by the fast reader (called directly, so that a
decline fails the test) and by :func:`delcheck.io.read_mesh` with the fast path
switched off (meshio), and the two MeshData must be equal field by field, with
equal dtypes and bit-identical floats. Variants the fast path declines must give
exactly meshio's result through :func:`read_mesh`. Absurd header counts and
truncated files must raise ReadError within a second.
"""

from __future__ import annotations

import contextlib
import dataclasses
import importlib
import io
import re
import time
from pathlib import Path
from unittest import mock

import engines
import meshio
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from delcheck import engine, formats
from delcheck.errors import ReadError
from delcheck.io import read_mesh, write_mesh
from delcheck.meshdata import MeshData

FIXTURES = Path(__file__).parent / "fixtures" / "formats"


# ---------------------------------------------------------------------------
# Helpers


@contextlib.contextmanager
def meshio_only():
    """read_mesh with the fast readers switched off (and formats.write declining)."""
    with mock.patch.object(formats, "read", return_value=None), mock.patch.object(formats, "write", return_value=False):
        yield


def read_meshio(path, file_format=None):
    """What read_mesh gives through meshio: a MeshData or the ReadError it raises."""
    with meshio_only():
        try:
            return read_mesh(path, file_format)
        except ReadError as exc:
            return exc


def read_fast(path, fmt):
    """The fast reader's result, called directly: declining raises and fails the test."""
    return importlib.import_module(f"delcheck.formats.{fmt}").read(path)


def bits(a):
    a = np.ascontiguousarray(a)
    return a.view(np.uint8) if a.dtype.kind == "f" else a


def assert_same_array(a, b, what):
    a, b = np.asarray(a), np.asarray(b)
    assert a.dtype == b.dtype, (what, a.dtype, b.dtype)
    assert a.shape == b.shape, (what, a.shape, b.shape)
    assert np.array_equal(bits(a), bits(b)), what


def assert_same_mesh(fast: MeshData, ref: MeshData):
    assert isinstance(ref, MeshData), f"meshio failed: {ref}"
    for name in ("points", "triangles", "lines"):
        assert_same_array(getattr(fast, name), getattr(ref, name), name)
    assert fast.ignored_cells == ref.ignored_cells
    for name in ("point_data", "triangle_data"):
        got, want = getattr(fast, name), getattr(ref, name)
        assert list(got) == list(want), (name, list(got), list(want))
        for key in want:
            assert_same_array(got[key], want[key], f"{name}[{key!r}]")
    assert fast.file_format == ref.file_format
    assert fast.path == ref.path


def read_plain_meshio(path):
    """meshio's own result, without the OBJ ``l`` lines that read_mesh adds to it."""
    from delcheck.formats import obj

    with mock.patch.object(obj, "read_polylines", return_value=np.zeros((0, 2), dtype=np.int64)):
        return read_meshio(path)


def check_obj_lines(mesh: MeshData, path: Path, lines):
    """`mesh` is plain meshio's but for its lines, which are `lines`, the segments the test wrote."""
    plain = read_plain_meshio(path)
    assert isinstance(plain, MeshData) and plain.lines.shape == (0, 2)  # meshio drops l lines
    assert_same_array(mesh.lines, np.array(lines, dtype=np.int64).reshape(-1, 2), "l segments")
    assert_same_mesh(dataclasses.replace(mesh, lines=plain.lines), plain)


def check_equal(path: Path, fmt: str, obj_lines=()) -> MeshData:
    """The fast reader reads `path` (no decline) exactly like the meshio path; read_mesh uses it.

    For OBJ, the meshio path is meshio plus the ``l`` segments, `obj_lines`.
    """
    fast = read_fast(path, fmt)
    ref = read_meshio(path)
    assert_same_mesh(fast, ref)
    assert_same_mesh(read_mesh(path), ref)
    if fmt == "obj":
        check_obj_lines(ref, path, obj_lines)
    return fast


def check_declined(path: Path, fmt: str, obj_lines=()):
    """The fast path hands `path` to meshio, and read_mesh gives the meshio path's result."""
    assert formats.read(path, fmt) is None
    ref = read_meshio(path)
    try:
        got = read_mesh(path)
    except ReadError as exc:
        assert isinstance(ref, ReadError) and str(exc) == str(ref)
    else:
        assert_same_mesh(got, ref)
        if fmt == "obj":
            check_obj_lines(ref, path, obj_lines)


def write(tmp_path: Path, name: str, content: str | bytes) -> Path:
    path = tmp_path / name
    path.write_bytes(content.encode() if isinstance(content, str) else content)
    return path


# ---------------------------------------------------------------------------
# OBJ

QUAD4 = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"

OBJ_CORPUS = {
    "basic": QUAD4 + "f 1 2 3\nf 1 3 4\n",
    "comments_blank_trailing": "# made by hand\n\n" + QUAD4.replace("\n", "   \n") + "\n# faces\nf 1 2 3  \n\n",
    "crlf": (QUAD4 + "f 1 2 3\nf 1 3 4\n").replace("\n", "\r\n"),
    "cr_only": (QUAD4 + "f 1 2 3\n").replace("\n", "\r"),
    "no_final_newline": QUAD4 + "f 1 2 3",
    "tabs_and_leading_space": "\tv\t0 0 0\n  v 1\t0 0\nv  1  1  0\t\n v 0 1 0\n\t f 1\t2 3\n",
    "normals_texcoords": QUAD4
    + "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    + "vn 0 0 1\n" * 4
    + "f 1/1/1 2/2/2 3/3/3\nf 1//1 3//3 4//4\nf 1/1 2/2 4/4\n",
    "interleaved_v_vn": "".join(f"v {x} {y} 0\nvn 0 0 1\nvt {x} {y} 0.5\n" for x, y in [(0, 0), (1, 0), (1, 1), (0, 1)])
    + "f 1 2 3\n",
    "negative_indices": QUAD4 + "f -4 -3 -2\nf 1 -2 -1\n",
    "quads_polygons_mixed": QUAD4
    + "v 2 0 0\nf 1 2 3\nf 1 2 3 4\nf 1 2 5 3 4\nf 2 3 4\nf 1 2\nf 3\nf 1 2 3 4\nf 4 1 2\n",
    "groups_objects_materials": "mtllib m.mtl\no thing\n"
    + QUAD4
    + "g left\nusemtl red\ns 1\nf 1 2 3\ns off\ng\ng right\nusemtl blue\n"
    "f 1 3 4\nf 1 2 3 4\nl 1 2\nvp 0.5\ncstype bezier\n",
    "faces_before_vertices": "f 1 2 3\n" + QUAD4,
    "two_dimensional": "v 0 0\nv 1 0\nv 0 1\nf 1 2 3\n",
    "float_forms": "v 1e-320 -0.0 1.7976931348623157e308\nv .5 5. +1E+3\nv 0.1 0.2 0.30000000000000004\n"
    "v 1e400 -1e400 4.9e-324\nv 123456789012345678901234567890 -0 00012.5000\nf 1 2 3\nf 3 4 5\n",
    "plus_and_zero_padded_indices": QUAD4 + "f +1 002 3\n",
    "utf8_comment": "# caf\u00e9 \u2014 \u00e9t\u00e9\n" + QUAD4 + "f 1 2 3\n",
    "utf8_names": "mtllib mat\u00e9riaux.mtl\no pi\u00e8ce\n"
    + QUAD4
    + "g c\u00f4t\u00e9\nusemtl rouge\u00a0vif\nf 1 2 3\n",
    "vertices_only": QUAD4,
    "keywords_lookalike": QUAD4 + "vx 1 2 3\nfo 1 2 3\nF 1 2 3\nV 9 9 9\n#v 9 9 9\nf 1 2 3\n",
    "large_indices": QUAD4 + "f 1 2 3000000000\n",
    "polylines": "v 0 0 0\nl 1 -1\n" + QUAD4[8:] + "f 1 2 3\nl 1 2 3 4 1\nl\t-1 -3\n  l 2/2 +4/1\r\nl 1 2  ",
}

# The segments of the corpus's l lines (meshio drops them): written by hand, 0-based.
OBJ_CORPUS_LINES = {
    "groups_objects_materials": [[0, 1]],
    "polylines": [[0, 0], [0, 1], [1, 2], [2, 3], [3, 0], [3, 1], [1, 3], [0, 1]],
}


@pytest.mark.parametrize("name", sorted(OBJ_CORPUS))
def test_obj_corpus_equals_meshio(tmp_path, name):
    check_equal(write(tmp_path, f"{name}.obj", OBJ_CORPUS[name]), "obj", OBJ_CORPUS_LINES.get(name, ()))


@pytest.mark.parametrize("name", sorted(OBJ_CORPUS))
def test_obj_corpus_equals_meshio_with_compiled_token_counts(tmp_path, name, monkeypatch):

    engines.compiled_module("delcheck._core")
    monkeypatch.setattr(engine, "COMPILED_TOKENS_MIN_BYTES", 0)
    check_equal(write(tmp_path, f"{name}.obj", OBJ_CORPUS[name]), "obj", OBJ_CORPUS_LINES.get(name, ()))


def test_compiled_token_counts_equal_numpy_ones():
    import delcheck.formats as formats

    count = engines.compiled_module("delcheck._core").count_tokens
    rng = np.random.default_rng(8)
    for _trial in range(200):
        a = rng.choice(np.frombuffer(b"ab1 \t\n\r\x00\x7f\xff", np.uint8), rng.integers(0, 60))
        starts = np.unique(rng.integers(0, max(len(a), 1), rng.integers(0, 8)))
        out = np.empty(len(starts), dtype=np.int64)
        count(a, starts.astype(np.int64), out)
        assert out.tolist() == formats.count_per_segment(formats.token_positions(a), starts).tolist(), (a, starts)


def _python_floats(text: bytes) -> list[float] | None:
    """float() of each whitespace-separated token, or None when one is not a float."""
    try:
        return [float(t) for t in text.split()]
    except ValueError:
        return None


FLOAT_SOUP = st.lists(st.sampled_from([b"1", b"0", b"9", b"-", b"+", b".", b"e", b"E", b" ", b"\n", b"\t", b"\r"]))


@settings(max_examples=400, deadline=None)
@given(FLOAT_SOUP.map(b"".join), st.integers(0, 3))
def test_compiled_float_parse_is_pythons_float_token_for_token(text, extra):
    """Where every token is a float, the compiled parse gives float(token) bit for bit; else it declines."""
    parse = engines.compiled_module("delcheck._core").parse_floats
    expected = _python_floats(text)
    out = np.full(len(text.split()) + extra, 7.0)
    got = parse(text, out)
    if expected is None:
        assert got == -1
    else:
        assert got == len(expected)
        assert out[:got].tobytes() == np.array(expected, dtype=np.float64).tobytes()
    short = np.empty(max(len(text.split()) - 1, 0))
    if text.split():
        assert parse(text, short) == -1  # more tokens than room: declined, never written past the end


@pytest.mark.parametrize(
    "token",
    [b"1e308", b"1e309", b"-1e999", b"4.9e-324", b"2e-324", b"2.2250738585072011e-308", b"0.1", b"-0", b"+.5e+1"],
)
def test_compiled_float_parse_at_the_edges_of_the_range(token):
    parse = engines.compiled_module("delcheck._core").parse_floats
    out = np.empty(2)
    assert parse(token + b"\n" + token, out) == 2
    assert out.tobytes() == np.array([float(token)] * 2).tobytes()
    assert formats.parse_floats(token, 1).tobytes() == np.array([float(token)]).tobytes()


@pytest.mark.parametrize("engine_name", ["compiled", "numpy"])
def test_parse_floats_is_pythons_float_on_both_engines(monkeypatch, engine_name):
    if engine_name == "numpy":
        monkeypatch.setenv("DELCHECK_ENGINE", "numpy")
    else:
        engines.compiled_module("delcheck._core")
    text = b" 1.5 -0 1e999\n.5e-3\t+7 2.2250738585072011e-308\r\n"
    assert formats.parse_floats(text, 6).tobytes() == np.array(_python_floats(text)).tobytes()
    for bad, count in ((text, 5), (text, 7), (b"1 2-3", 2), (b"1e", 1)):
        with pytest.raises(formats._Unsupported):
            formats.parse_floats(bad, count)


def test_obj_details(tmp_path):
    m = check_equal(write(tmp_path, "a.obj", OBJ_CORPUS["quads_polygons_mixed"]), "obj")
    assert m.triangles.tolist() == [[0, 1, 2], [1, 2, 3], [3, 0, 1]]
    assert m.ignored_cells == {"quad": 2, "polygon": 3}
    m = check_equal(write(tmp_path, "b.obj", OBJ_CORPUS["negative_indices"]), "obj")
    assert m.triangles.tolist() == [[-5, -4, -3], [0, -3, -2]]  # meshio subtracts one, relative or not
    m = check_equal(write(tmp_path, "c.obj", OBJ_CORPUS["groups_objects_materials"]), "obj", [[0, 1]])
    assert m.triangle_data["obj:group_ids"].tolist() == [0, 2]
    m = check_equal(write(tmp_path, "d.obj", OBJ_CORPUS["normals_texcoords"]), "obj")
    assert m.point_data["obj:vt"].shape == (4, 2) and m.point_data["obj:vn"].shape == (4, 3)


OBJ_DECLINED = {
    "nan": "v nan 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n",
    "underscores": "v 1_000 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "tail_garbage": QUAD4 + "f 1/a 2/b 3\n",
    "four_values": "v 0 0 0 1\nv 1 0 0 1\nv 0 1 0 1\nf 1 2 3\n",
    "ragged": "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n",
    "normals_count": QUAD4 + "vn 0 0 1\nf 1 2 3\n",
    "empty_face": QUAD4 + "f\n",
    "bad_index": QUAD4 + "f 1 2 x\n",
    "float_index": QUAD4 + "f 1 2 3.0\n",
    "slash_first": QUAD4 + "f /1 2 3\n",
    "no_vertices": "# nothing\nf 1 2 3\n",
    "latin1": b"# caf\xe9\n" + QUAD4.encode() + b"f 1 2 3\n",
    "non_ascii_in_data": "v 0 0 0\nv 1 0 0\nv 0 1 0\u00a0\nf 1 2 3\n",
    "non_ascii_space_after_keyword": "v 0 0 0\nv 1 0 0\nv\u00a00 1 0\nf 1 2 3\n",
    "non_ascii_space_before_keyword": "v 0 0 0\nv 1 0 0\n\u3000v 0 1 0\nf 1 2 3\n",
    "non_ascii_keyword": QUAD4 + "usemtl\u00e9 x\nf 1 2 3\n",
    "bom": "\ufeffv 0 0 0\n" + QUAD4 + "f 1 2 3\n",
    "l_non_ascii_space": QUAD4 + "f 1 2 3\nl 1\u00a0-1\n",
    "l_one_item": QUAD4 + "f 1 2 3\nl 2\n",
    "l_bad_item": QUAD4 + "f 1 2 3\nl 1 2/x\n",
    "l_zero": QUAD4 + "f 1 2 3\nl 0 1\n",
    "l_and_bad_vertex": "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\nl 1\n",
}

# Declined files' l segments, where the meshio path reads them (str.split takes U+00A0 as a space).
OBJ_DECLINED_LINES = {"l_non_ascii_space": [[0, 3]]}


@pytest.mark.parametrize("name", sorted(OBJ_DECLINED))
def test_obj_declined_variants_give_meshio_result(tmp_path, name):
    check_declined(write(tmp_path, f"{name}.obj", OBJ_DECLINED[name]), "obj", OBJ_DECLINED_LINES.get(name, ()))


@pytest.mark.parametrize("name", ["l_one_item", "l_bad_item", "l_zero"])
def test_obj_malformed_l_lines_are_read_errors(tmp_path, name):
    path = write(tmp_path, f"{name}.obj", OBJ_DECLINED[name])
    assert isinstance(read_plain_meshio(path), MeshData)  # meshio reads the rest: the l line is the error
    with pytest.raises(ReadError, match=r"^not a valid obj file: an l (line|item) "):
        read_mesh(path)


# ---------------------------------------------------------------------------
# OFF

OFF_CORPUS = {
    "basic": "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n",
    "comments_blank": "OFF\n# a comment\n\n   # indented comment\n\t\n4 2 6\n"
    "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n",
    "crlf": "OFF\r\n3 1 0\r\n0 0 0\r\n1 0 0\r\n0 1 0\r\n3 0 1 2\r\n",
    "one_line_data": "OFF\n3 1 0\n0 0 0 1 0 0 0 1 0 3 0 1 2",
    "no_faces": "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n",
    "tabs_and_spaces": "OFF\n3 1 0\n0\t0   0\n 1 0 0 \n0 1 0\n3\t0  1 2\t\n",
    "color_single_face": "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 255 0 0\n",
    "trailing_garbage": "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\nthis is not read\n",
    "counts_field_three_anything": "OFF\n3 1 whatever\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "float_forms": "OFF\n3 1 0\n1e-320 -0.0 1e400\n.5 5. +1E+3\n0.1 0.2 0.30000000000000004\n3 0 1 2\n",
}


@pytest.mark.parametrize("name", sorted(OFF_CORPUS))
def test_off_corpus_equals_meshio(tmp_path, name):
    check_equal(write(tmp_path, f"{name}.off", OFF_CORPUS[name]), "off")


OFF_DECLINED = {
    "colors_on_faces": "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 255 0\n",
    "float_colors_on_faces": "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 0.5 0 0\n3 0 2 3 0 0.5 0\n",
    "quad": "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
    "coff": "COFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "counts_on_first_line": "OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "double_space_counts": "OFF\n3  1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "negative_count": "OFF\n-1 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "nan": "OFF\n3 1 0\nnan 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
    "cr_only": "OFF\r3 1 0\r0 0 0\r1 0 0\r0 1 0\r3 0 1 2\r",
    "only_header": "OFF\n",
    "comment_in_data": "OFF\n3 1 0\n0 0 0\n# c\n1 0 0\n0 1 0\n3 0 1 2\n",
}


@pytest.mark.parametrize("name", sorted(OFF_DECLINED))
def test_off_declined_variants_give_meshio_result(tmp_path, name):
    check_declined(write(tmp_path, f"{name}.off", OFF_DECLINED[name]), "off")


# ---------------------------------------------------------------------------
# PLY

PLY_TYPES = {
    "char": "i1",
    "uchar": "u1",
    "short": "i2",
    "ushort": "u2",
    "int": "i4",
    "uint": "u4",
    "float": "f4",
    "double": "f8",
    "int8": "i1",
    "uint8": "u1",
    "int16": "i2",
    "uint16": "u2",
    "int32": "i4",
    "uint32": "u4",
    "int64": "i8",
    "uint64": "u8",
    "float32": "f4",
    "float64": "f8",
}


def ply_bytes(encoding, props, columns, faces=None, count_type="uchar", index_type="int", header_extra=(), crlf=False):
    """A PLY file: vertex properties [(type, name)], their columns, faces as lists."""
    order = {"ascii": None, "binary_little_endian": "<", "binary_big_endian": ">"}[encoding]
    n = len(columns[0])
    head = ["ply", f"format {encoding} 1.0", "comment test file", "obj_info generated", f"element vertex {n}"]
    head += [f"property {t} {name}" for t, name in props]
    if faces is not None:
        head += [f"element face {len(faces)}", f"property list {count_type} {index_type} vertex_indices"]
    head += list(header_extra) + ["end_header"]
    nl = "\r\n" if crlf else "\n"
    out = (nl.join(head) + nl).encode()
    if order is None:
        rows = [
            " ".join(
                repr(float(c[i])) if PLY_TYPES[t][0] == "f" else str(int(c[i])) for (t, _), c in zip(props, columns)
            )
            for i in range(n)
        ]
        out += (nl.join(rows) + nl).encode()
        if faces is not None:
            out += "".join(f"{len(f)} " + " ".join(map(str, f)) + nl for f in faces).encode()
    else:
        rec = np.empty(n, np.dtype([(name, order + PLY_TYPES[t]) for t, name in props]))
        for (_, name), c in zip(props, columns):
            rec[name] = c
        out += rec.tobytes()
        for f in faces or []:
            out += (
                np.array([len(f)], order + PLY_TYPES[count_type]).tobytes()
                + np.array(f, order + PLY_TYPES[index_type]).tobytes()
            )
    return out


ENCODINGS = ["ascii", "binary_little_endian", "binary_big_endian"]
_rng = np.random.default_rng(7)
X, Y, Z = _rng.standard_normal((3, 6)) * 10.0 ** _rng.integers(-30, 30, (3, 6))
XYZ_D = [("double", "x"), ("double", "y"), ("double", "z")]
XYZ_F = [("float", "x"), ("float", "y"), ("float", "z")]
TRIS = [[0, 1, 2], [1, 2, 3], [2, 3, 4], [3, 4, 5]]
MIXED = [[0, 1, 2], [0, 1, 2, 3], [3, 4, 5], [1, 2], [0], [0, 1, 2, 3, 4], [2, 3, 4], [4, 5]]

PLY_CORPUS = {}
for _enc in ENCODINGS:
    PLY_CORPUS[f"{_enc}-float"] = ply_bytes(_enc, XYZ_F, [X, Y, Z], TRIS)
    PLY_CORPUS[f"{_enc}-double"] = ply_bytes(_enc, XYZ_D, [X, Y, Z], TRIS)
    PLY_CORPUS[f"{_enc}-int-coords"] = ply_bytes(
        _enc, [("int", "x"), ("int", "y"), ("uint", "z")], [np.arange(6) - 3, np.arange(6) * 7, np.arange(6)], TRIS
    )
    PLY_CORPUS[f"{_enc}-colors-normals"] = ply_bytes(
        _enc,
        XYZ_F
        + [
            ("float", "nx"),
            ("float", "ny"),
            ("float", "nz"),
            ("uchar", "red"),
            ("uchar", "green"),
            ("uchar", "blue"),
            ("int", "label"),
            ("double", "quality"),
        ],
        [X, Y, Z, Y, Z, X, np.array([0, 255, 3, 4, 200, 1]), np.arange(6), np.arange(6) * 40, -np.arange(6), X * Y],
        TRIS,
    )
    PLY_CORPUS[f"{_enc}-mixed-sizes"] = ply_bytes(_enc, XYZ_D, [X, Y, Z], MIXED)
    PLY_CORPUS[f"{_enc}-int-count-uint-index"] = ply_bytes(
        _enc, XYZ_D, [X, Y, Z], MIXED, count_type="int", index_type="uint"
    )
    PLY_CORPUS[f"{_enc}-uint8-int32"] = ply_bytes(_enc, XYZ_D, [X, Y, Z], TRIS, count_type="uint8", index_type="int32")
    PLY_CORPUS[f"{_enc}-no-faces"] = ply_bytes(_enc, XYZ_D, [X, Y, Z])
    PLY_CORPUS[f"{_enc}-zero-faces"] = ply_bytes(_enc, XYZ_D, [X, Y, Z], [])
    PLY_CORPUS[f"{_enc}-only-quads"] = ply_bytes(_enc, XYZ_D, [X, Y, Z], [[0, 1, 2, 3], [2, 3, 4, 5]])
for _enc in ENCODINGS[1:]:
    PLY_CORPUS[f"{_enc}-xyz-not-first"] = ply_bytes(
        _enc, [("float", "nx"), ("double", "z"), ("double", "x"), ("float", "y")], [Y, Z, X, Y], TRIS
    )
    PLY_CORPUS[f"{_enc}-long-lists"] = ply_bytes(_enc, XYZ_D, [X, Y, Z], [[0, 1, 2] * 70, [0, 1, 2]])
    PLY_CORPUS[f"{_enc}-int64-index"] = ply_bytes(_enc, XYZ_D, [X, Y, Z], TRIS, count_type="uint8", index_type="int64")
PLY_CORPUS["ascii-crlf"] = ply_bytes("ascii", XYZ_D, [X, Y, Z], MIXED, crlf=True)
PLY_CORPUS["binary-crlf-header"] = ply_bytes("binary_little_endian", XYZ_D, [X, Y, Z], TRIS, crlf=True)
PLY_CORPUS["ascii-2d-with-data"] = ply_bytes(
    "ascii", [("double", "x"), ("double", "y"), ("float", "h")], [X, Y, Z], TRIS
)
PLY_CORPUS["ascii-char-short"] = ply_bytes(
    "ascii",
    XYZ_D + [("char", "c"), ("short", "s"), ("ushort", "u")],
    [X, Y, Z, np.arange(6) - 3, np.arange(6) * -1000, np.arange(6) * 1000],
    TRIS,
)
PLY_CORPUS["ascii-uchar-list-150"] = ply_bytes("ascii", XYZ_D, [X, Y, Z], [list(range(6)) * 25, [0, 1, 2]])


@pytest.mark.parametrize("name", sorted(PLY_CORPUS))
def test_ply_corpus_equals_meshio(tmp_path, name):
    check_equal(write(tmp_path, f"{name}.ply", PLY_CORPUS[name]), "ply")


def test_ply_details(tmp_path):
    m = check_equal(write(tmp_path, "a.ply", PLY_CORPUS["binary_big_endian-colors-normals"]), "ply")
    assert m.point_data["red"].dtype == np.dtype(">i1")  # meshio's binary table reads uchar as signed
    assert m.point_data["red"].tolist() == [0, -1, 3, 4, -56, 1]
    m = check_equal(write(tmp_path, "b.ply", PLY_CORPUS["ascii-colors-normals"]), "ply")
    assert m.point_data["red"].dtype == np.dtype("u1") and m.point_data["red"].tolist() == [0, 255, 3, 4, 200, 1]
    m = check_equal(write(tmp_path, "c.ply", PLY_CORPUS["binary_little_endian-mixed-sizes"]), "ply")
    assert m.triangles.tolist() == [[0, 1, 2], [3, 4, 5], [2, 3, 4]]
    assert m.lines.tolist() == [[1, 2], [4, 5]]
    assert m.ignored_cells == {"quad": 1, "vertex": 1, "polygon": 1}


@pytest.mark.parametrize("order", ["<", ">"])
def test_ply_many_mixed_faces_compiled_walk(tmp_path, order):
    """Enough mixed-size binary faces for the compiled walk; cut inside them: ReadError."""

    rng = np.random.default_rng(5)
    n_faces = engine.COMPILED_PLY_WALK_MIN_FACES + 1000
    sizes = rng.choice([3, 4, 3, 5, 2], n_faces)
    pts = rng.standard_normal((500, 3))
    head = (
        f"ply\nformat binary_{'little' if order == '<' else 'big'}_endian 1.0\nelement vertex 500\n"
        "property double x\nproperty double y\nproperty double z\n"
        f"element face {n_faces}\nproperty list uchar uint vertex_indices\nend_header\n"
    ).encode()
    counts = sizes.astype(np.uint8)
    idx = rng.integers(0, 500, int(sizes.sum())).astype(order + "u4")
    # interleave count bytes and index bytes
    row_bytes = 1 + 4 * sizes
    out = np.zeros(int(row_bytes.sum()), np.uint8)
    row_start = np.cumsum(row_bytes) - row_bytes
    out[row_start] = counts
    keep = np.ones(len(out), bool)
    keep[row_start] = False
    out[keep] = np.frombuffer(idx.tobytes(), np.uint8)
    data = head + pts.astype(order + "f8").tobytes() + out.tobytes()
    path = write(tmp_path, "many.ply", data)
    m = check_equal(path, "ply")
    assert len(m.triangles) == int(np.count_nonzero(sizes == 3)) and len(m.lines) == int(np.count_nonzero(sizes == 2))
    path.write_bytes(data[: len(data) - 7])
    with pytest.raises(ReadError, match="truncated"):
        read_fast(path, "ply")


def _face_colors(enc):
    head = ply_bytes(
        enc,
        XYZ_D,
        [X, Y, Z],
        None,
        header_extra=["element face 1", "property list uchar int vertex_indices", "property uchar red"],
    )
    return head + (b"3 0 1 2 255\n" if enc == "ascii" else b"\x03" + np.array([0, 1, 2], "<i4").tobytes() + b"\xff")


PLY_DECLINED = {
    "face-colors-ascii": _face_colors("ascii"),
    "face-colors-binary": _face_colors("binary_little_endian"),
    "vertex-index-name": ply_bytes(
        "binary_little_endian",
        XYZ_D,
        [X, Y, Z],
        None,
        header_extra=["element face 0", "property list uchar int vertex_index"],
    ),
    "float64-binary": ply_bytes(
        "binary_little_endian", [("float64", "x"), ("float64", "y"), ("float64", "z")], [X, Y, Z], TRIS
    ),
    "int16-ascii": ply_bytes("ascii", XYZ_D + [("int16", "q")], [X, Y, Z, X * 0], TRIS),
    "edge-element": ply_bytes("ascii", XYZ_D, [X, Y, Z], TRIS, header_extra=["element edge 0", "property int vertex1"]),
    "ascii-comment-in-data": ply_bytes("ascii", XYZ_D, [X, Y, Z], TRIS).replace(b"end_header\n", b"end_header\n# c\n"),
    "ascii-blank-in-data": ply_bytes("ascii", XYZ_D, [X, Y, Z], TRIS).replace(b"end_header\n", b"end_header\n\n"),
    "ascii-nan": ply_bytes("ascii", XYZ_D, [np.full(6, np.nan), Y, Z], TRIS),
    "ascii-float-in-int-property": ply_bytes("ascii", XYZ_D + [("int", "k")], [X, Y, Z, X], TRIS).replace(
        b" 0\n", b" 0.0\n", 1
    ),
    "ascii-2-props": ply_bytes("ascii", [("double", "x"), ("double", "y")], [X, Y], TRIS),
    "ascii-renamed-property": ply_bytes("ascii", XYZ_D + [("float", "a-b")], [X, Y, Z, X], TRIS),
    "ascii-extra-face-values": ply_bytes("ascii", XYZ_D, [X, Y, Z], TRIS).replace(b"3 0 1 2\n", b"3 0 1 2 9 9\n"),
    "binary-no-z": ply_bytes("binary_little_endian", [("double", "x"), ("double", "y")], [X, Y], TRIS),
    "empty-face-binary": ply_bytes("binary_little_endian", XYZ_D, [X, Y, Z], [[0, 1, 2], []]),
    "float-indices": ply_bytes("binary_little_endian", XYZ_D, [X, Y, Z], TRIS, index_type="float"),
    "not-ply": b"plyx\nformat ascii 1.0\nend_header\n",
    "unknown-format": b"ply\nformat ascii 2.0\nelement vertex 0\nend_header\n",
    "header-only": b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n",
    "faces-before-vertices": b"ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\n"
    b"element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n",
}


@pytest.mark.parametrize("name", sorted(PLY_DECLINED))
def test_ply_declined_variants_give_meshio_result(tmp_path, name):
    check_declined(write(tmp_path, f"{name}.ply", PLY_DECLINED[name]), "ply")


# ---------------------------------------------------------------------------
# Committed fixtures (written by other tools' conventions)


@pytest.mark.parametrize("path", sorted(FIXTURES.glob("*.*")), ids=lambda p: p.name)
def test_fixture_files_equal_meshio(path):
    check_equal(path, path.suffix[1:])


def test_explicit_file_format_uses_the_fast_path(tmp_path):
    path = write(tmp_path, "mesh.txt", OBJ_CORPUS["basic"])
    with mock.patch.object(meshio, "read", side_effect=AssertionError("meshio used")):
        m = read_mesh(path, file_format="obj")
    assert m.file_format == "obj" and m.triangles.tolist() == [[0, 1, 2], [0, 2, 3]]
    assert_same_mesh(m, read_meshio(path, "obj"))


# ---------------------------------------------------------------------------
# Absurd counts and truncation: ReadError, at once


def _ply_header(enc, n_verts, n_faces=None):
    head = f"ply\nformat {enc} 1.0\nelement vertex {n_verts}\nproperty double x\nproperty double y\nproperty double z\n"
    if n_faces is not None:
        head += f"element face {n_faces}\nproperty list uchar int vertex_indices\n"
    return (head + "end_header\n").encode()


def _truncations():
    cases = {
        "absurd.off": b"OFF\n999999999999 999999999999 0\n0 0 0\n",
        "absurd-faces.off": b"OFF\n3 999999999999 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        "cut-vertices.off": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n",
        "cut-faces.off": b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n",
    }
    for enc in ENCODINGS:
        body = ply_bytes(enc, XYZ_D, [X, Y, Z], MIXED)[len(_ply_header(enc, 6, len(MIXED))) :]
        cases[f"absurd-vertices-{enc}.ply"] = _ply_header(enc, 99999999999, 2) + body
        cases[f"absurd-faces-{enc}.ply"] = _ply_header(enc, 6, 99999999999) + body
        cases[f"absurd-vertices-no-faces-{enc}.ply"] = _ply_header(enc, 99999999999) + body
        full = ply_bytes(enc, XYZ_D, [X, Y, Z], MIXED)
        start = len(_ply_header(enc, 6, len(MIXED)))
        for frac in (0.3, 0.7, 0.95):
            cut = start + int((len(full) - start) * frac)
            if enc == "ascii":
                cut = full.rindex(b"\n", 0, cut) + 1  # whole lines: meshio notices only missing lines
            cases[f"cut-{frac}-{enc}.ply"] = full[:cut]
    return cases


TRUNCATED = _truncations()


@pytest.mark.parametrize("name", sorted(TRUNCATED))
def test_absurd_counts_and_truncation_raise_read_error_quickly(tmp_path, name):
    path = write(tmp_path, name, TRUNCATED[name])
    t0 = time.perf_counter()
    with pytest.raises(ReadError, match="truncated"):
        read_fast(path, path.suffix[1:])
    with pytest.raises(ReadError, match="truncated"):
        read_mesh(path)
    assert time.perf_counter() - t0 < 1.0


def test_truncated_at_every_byte_never_escapes(tmp_path):
    """Cut a binary PLY with mixed faces at every offset: a mesh or a ReadError, never a traceback."""
    full = PLY_CORPUS["binary_big_endian-mixed-sizes"]
    path = tmp_path / "cut.ply"
    for cut in range(1, len(full)):
        path.write_bytes(full[:cut])
        try:
            read_mesh(path)
        except ReadError:
            pass


# ---------------------------------------------------------------------------
# Writing


def _stamp_free(data: bytes) -> bytes:
    return re.sub(rb"comment [^\n]*\n", b"", data, count=1)


def write_both(directory: Path, pts, tris, pdata=None, name="m"):
    """The same mesh through formats.write and through meshio's writer: (fast path, meshio path)."""
    pts = np.asarray(pts, dtype=np.float64)
    if pts.shape[1] == 2:  # as write_mesh pads for PLY
        pts = np.column_stack([pts, np.zeros(len(pts))])
    tris = np.asarray(tris).astype(np.int32).reshape(-1, 3)
    fast, slow = directory / f"{name}-fast.ply", directory / f"{name}-meshio.ply"
    assert formats.write(fast, "ply", pts, tris, pdata or {})
    with mock.patch("warnings.warn"):
        meshio.write(slow, meshio.Mesh(pts, [("triangle", tris)], point_data=dict(pdata or {})), binary=True)
    return fast, slow


def test_fast_ply_writer_matches_meshio_bytes_and_reads_back(tmp_path):
    rng = np.random.default_rng(3)
    pts = rng.standard_normal((50, 3))
    tris = rng.integers(0, 50, (80, 3))
    pdata = {
        "h": rng.standard_normal(50),
        "k": np.arange(50, dtype=np.int32),
        "f": rng.random(50).astype(np.float32),
        "u": np.arange(50, dtype=np.uint8),
        "vec": rng.standard_normal((50, 3)),
    }
    fast, slow = write_both(tmp_path, pts, tris, pdata)
    assert b"written by delcheck" in fast.read_bytes()[:200] and b"meshio" in slow.read_bytes()[:200]
    assert _stamp_free(fast.read_bytes()) == _stamp_free(slow.read_bytes())
    back = meshio.read(fast)
    assert np.array_equal(bits(back.points), bits(pts))
    assert np.array_equal(back.cells_dict["triangle"], tris)
    assert sorted(back.point_data) == ["f", "h", "k", "u"]  # multi-component data dropped, as meshio drops it
    for key in ("f", "h", "k"):
        assert_same_array(back.point_data[key], pdata[key], key)
    assert_same_mesh(read_fast(fast, "ply"), read_meshio(fast))


def test_fast_ply_writer_without_triangles(tmp_path):
    fast, slow = write_both(tmp_path, [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]], np.zeros((0, 3), int))
    assert b"element face" not in fast.read_bytes()
    assert _stamp_free(fast.read_bytes()) == _stamp_free(slow.read_bytes())
    assert_same_mesh(read_fast(fast, "ply"), read_meshio(fast))


@pytest.mark.parametrize(
    "pdata",
    [
        {"a b": np.arange(3.0)},
        {"x": np.arange(3.0)},
        {"flag": np.array([True, False, True])},
        {"c": np.arange(3, dtype=np.complex128)},
        {"s": np.array(["a", "b", "c"])},
    ],
    ids=["space-in-name", "name-x", "bool", "complex", "strings"],
)
def test_fast_ply_writer_declines_what_it_does_not_write_like_meshio(tmp_path, pdata):
    pts = np.eye(3)
    tris = np.array([[0, 1, 2]], dtype=np.int32)
    assert not formats.write(tmp_path / "t.ply", "ply", pts, tris, pdata)
    assert not (tmp_path / "t.ply").exists()


def test_fast_writers_only_for_their_formats_and_types(tmp_path):
    pts, tris = np.eye(3), np.array([[0, 1, 2]], dtype=np.int32)
    assert not formats.write(tmp_path / "t.vtk", "vtk", pts, tris)
    for binary in (True, False):  # write_mesh passes int32 for PLY
        assert not formats.write(tmp_path / "t.ply", "ply", pts, tris.astype(np.int64), binary=binary)
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------------------
# Text writers (OBJ, OFF, ASCII PLY): meshio's bytes but for the comment line

TEXT_WRITERS = [("obj", True), ("off", True), ("ply", False)]
TEXT_IDS = ["obj", "off", "ply-ascii"]


def _unstamped(data: bytes, fmt: str) -> bytes:
    """The file without the writer's comment line (meshio's holds its version and the time)."""
    if fmt == "ply":
        return _stamp_free(data)
    lines = data.split(b"\n")
    at = 0 if fmt == "obj" else 1  # OBJ: the first line; OFF: the line after "OFF"
    assert lines[at].startswith(b"# ")
    return b"\n".join(lines[:at] + lines[at + 1 :])


def write_text_both(directory: Path, fmt: str, binary: bool, pts, tris, pdata=None, name="m"):
    """formats.write and meshio's writer on the same data, as write_mesh passes it: (fast, meshio)."""
    pts = np.asarray(pts, dtype=np.float64)
    if pts.shape[1] == 2:  # as write_mesh pads for OBJ, OFF and PLY
        pts = np.column_stack([pts, np.zeros(len(pts))])
    tris = np.asarray(tris).astype(np.int32 if fmt == "ply" else np.int64).reshape(-1, 3)
    fast, slow = directory / f"{name}-fast.{fmt}", directory / f"{name}-meshio.{fmt}"
    assert formats.write(fast, fmt, pts, tris, pdata or {}, binary=binary)
    kwargs = {"binary": binary} if fmt == "ply" else {}
    with mock.patch("warnings.warn"):
        meshio.write(
            slow, meshio.Mesh(pts, [("triangle", tris)], point_data=dict(pdata or {})), file_format=fmt, **kwargs
        )
    assert b"written by delcheck" in fast.read_bytes()[:200] and b"meshio" in slow.read_bytes()[:200]
    assert _unstamped(fast.read_bytes(), fmt) == _unstamped(slow.read_bytes(), fmt)
    return fast, slow


EXTREMES = [
    0.0,
    -0.0,
    5e-324,
    -5e-324,
    2.2250738585072014e-308,
    2.225073858507201e-308,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    1e16,
    9999999999999998.0,
    1e15,
    1e-5,
    1e-4,
    0.0001,
    9.999999999999999e-5,
    2.0**53,
    2.0**53 + 2,
    9007199254740993.0,
    2.0**63,
    2.0**64,
    1e22,
    1e23,
    0.1,
    1 / 3,
    123456789.123456789,
]


def extreme_points(n: int = 60, seed: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pts = rng.standard_normal((n, 3)) * 10.0 ** rng.integers(-20, 20, (n, 3))
    flat = pts.ravel()
    flat[: len(EXTREMES)] = EXTREMES
    flat[len(EXTREMES) : 2 * len(EXTREMES)] = np.negative(EXTREMES)
    return pts


def test_float_text_is_meshios_format_of_numpy_floats():
    """meshio writes f"{x}" / "{}".format(x) of numpy floats; the writers use %r of tolist() values."""
    rng = np.random.default_rng(5)
    bit_patterns = rng.integers(0, 2**64, 20_000, dtype=np.uint64).view(np.float64)
    powers = 10.0 ** np.arange(-323, 309, dtype=np.float64)
    corpus = np.concatenate(
        [
            EXTREMES,
            np.negative(EXTREMES),
            bit_patterns[np.isfinite(bit_patterns)],
            powers,
            np.nextafter(powers, 0),
            np.nextafter(powers, np.inf),
            np.ldexp(1.0, np.arange(-1074, 1024)),  # every power of two, subnormals included
            rng.integers(1, 2**52, 2000).astype(np.float64) * 5e-324,  # subnormals
            np.arange(-2000, 2000) / 8.0,
            2.0**53 + np.arange(-8, 9),
            rng.standard_normal(2000),
        ]
    )
    corpus = corpus[: len(corpus) // 3 * 3].reshape(-1, 3)
    out = io.BytesIO()
    formats.write_rows(out, "v %r %r %r\n", [corpus])  # the writers' formatting, in blocks
    fast = out.getvalue().decode()
    assert fast == "".join([f"v {p[0]} {p[1]} {p[2]}\n" for p in corpus])  # meshio's OBJ writer
    fmt = " ".join(["{}"] * 3)
    assert fast == "".join(["v " + fmt.format(*row) + "\n" for row in corpus])  # meshio's OFF and PLY writers
    assert fast == "".join(["v " + " ".join(str(x) for x in row) + "\n" for row in corpus])  # numpy's str()
    # float32 point data as float64 repr, integers of every size as %d: meshio's "{}".format of numpy scalars
    f32 = rng.integers(0, 2**32, 20_000, dtype=np.uint64).astype(np.uint32).view(np.float32)
    f32 = f32[np.isfinite(f32)]
    ints = [
        np.array([np.iinfo(t).min, -1 if np.iinfo(t).min else 1, 0, np.iinfo(t).max], dtype=t)
        for t in (np.int8, np.int32, np.int64, np.uint8, np.uint16, np.uint32, np.uint64)
    ]
    out = io.BytesIO()
    formats.write_rows(out, "%r" + " %d" * len(ints) + "\n", [f32[:4].astype(np.float64), *ints])
    rows = np.rec.fromarrays([f32[:4], *ints])  # as meshio's ASCII PLY writer builds them
    assert out.getvalue().decode() == "".join([" ".join(["{}"] * len(rows[0])).format(*row) + "\n" for row in rows])
    out = io.BytesIO()
    formats.write_rows(out, "%r\n", [f32.astype(np.float64)])
    assert out.getvalue().decode() == "".join([f"{x}\n" for x in f32])


@pytest.mark.parametrize("fmt,binary", TEXT_WRITERS, ids=TEXT_IDS)
def test_fast_text_writer_matches_meshio_bytes_and_reads_back(tmp_path, fmt, binary):
    rng = np.random.default_rng(7)
    pts = extreme_points()
    tris = rng.integers(0, len(pts), (90, 3))
    pdata = {
        "h": rng.standard_normal(60),
        "k": np.arange(60, dtype=np.int32) - 30,
        "s": np.arange(60, dtype=np.uint16),
        "f": rng.random(60).astype(np.float32),
        "u": np.arange(60, dtype=np.uint64) + np.uint64(2**53 - 60),
        "b": np.full(60, -128, dtype=np.int8),
        "vec": rng.standard_normal((60, 3)),
    }
    fast, _ = write_text_both(tmp_path, fmt, binary, pts, tris, pdata)
    back = read_meshio(fast)
    assert np.array_equal(bits(back.points), bits(pts)) and np.array_equal(back.triangles, tris)
    assert_same_mesh(read_fast(fast, fmt), back)
    if fmt == "ply":
        assert sorted(back.point_data) == [
            "b",
            "f",
            "h",
            "k",
            "s",
            "u",
        ]  # multi-component data dropped, as meshio drops it
        for key in ("h", "k", "u", "b", "s"):
            assert np.array_equal(back.point_data[key], pdata[key])
        assert np.array_equal(back.point_data["f"].astype(np.float32), pdata["f"])
    # integers beyond 2**53 are written exactly (readers go through float64 and do not get them back)
    write_text_both(
        tmp_path,
        fmt,
        binary,
        pts,
        tris,
        {"u": np.full(60, np.iinfo(np.uint64).max, dtype=np.uint64), "i": np.full(60, np.iinfo(np.int64).min)},
        name="big",
    )


@pytest.mark.parametrize("fmt,binary", TEXT_WRITERS, ids=TEXT_IDS)
@pytest.mark.parametrize("m", [0, 1])
def test_fast_text_writer_2d_points_and_few_or_no_triangles(tmp_path, fmt, binary, m):
    pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.5, 1e-300]]
    fast, _ = write_text_both(tmp_path, fmt, binary, pts, [[0, 1, 2]][:m], {"h": np.arange(4.0)})
    assert_same_mesh(read_fast(fast, fmt), read_meshio(fast))
    assert read_meshio(fast).triangles.shape == (m, 3)


@pytest.mark.parametrize("fmt,binary", TEXT_WRITERS, ids=TEXT_IDS)
@pytest.mark.parametrize("with_data", [False, True])
def test_fast_text_writer_in_blocks_matches_meshio_bytes(tmp_path, monkeypatch, fmt, binary, with_data):
    """The text writers format blocks of rows: every block boundary lands right."""
    monkeypatch.setattr(formats, "_TEXT_ROWS", 7)  # 50 points, 80 faces: blocks of 7 and a short last one
    rng = np.random.default_rng(8)
    pts = extreme_points(50, seed=1)
    tris = rng.integers(0, 50, (80, 3))
    pdata = {"h": rng.standard_normal(50), "k": np.arange(50, dtype=np.int32)} if with_data else None
    write_text_both(tmp_path, fmt, binary, pts, tris, pdata)
    write_text_both(tmp_path, fmt, binary, np.asfortranarray(pts), tris, pdata, name="f")  # not C-contiguous
    write_text_both(
        tmp_path,
        fmt,
        binary,
        pts[:14],
        tris[tris.max(axis=1) < 14][:7],
        pdata and {k: v[:14] for k, v in pdata.items()},
        name="exact",
    )  # whole blocks only


_POINTS = np.eye(3)
_TRIS = np.array([[0, 1, 2]])


def _with(**kw):
    case = {"pts": _POINTS, "tris": _TRIS, "pdata": {}}
    case.update(kw)
    return case


TEXT_DECLINES = {
    "nan": _with(pts=np.array([[0.0, 0.0, 0.0], [1.0, np.nan, 0.0], [0.0, 1.0, 0.0]])),
    "inf": _with(pts=np.array([[0.0, 0.0, 0.0], [1.0, 0.0, np.inf], [0.0, 1.0, 0.0]])),
    "-inf": _with(pts=np.array([[-np.inf, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])),
    "no-points": _with(pts=np.zeros((0, 3)), tris=np.zeros((0, 3), dtype=np.int64)),
    "2d-points": _with(pts=_POINTS[:, :2].copy()),
    "4-columns": _with(pts=np.eye(3, 4)),
    "float32-points": _with(pts=_POINTS.astype(np.float32)),
    "1d-points": _with(pts=np.zeros(9)),
    "quads": _with(pts=np.eye(4, 3), tris=np.array([[0, 1, 2, 3]])),
    "lines": _with(tris=np.array([[0, 1]])),
    "float-indices": _with(tris=_TRIS.astype(np.float64)),
    "int16-indices": _with(tris=_TRIS.astype(np.int16)),
    "uint64-indices": _with(tris=_TRIS.astype(np.uint64)),
    "1d-indices": _with(tris=np.array([0, 1, 2])),
}
PLY_TEXT_DECLINES = {
    "int64-indices": _with(tris=_TRIS.astype(np.int64)),
    "nan-data": _with(pdata={"h": np.array([0.0, np.nan, 1.0])}),
    "inf-float32-data": _with(pdata={"h": np.array([0.0, np.inf, 1.0], dtype=np.float32)}),
    "space-in-name": _with(pdata={"a b": np.arange(3.0)}),
    "name-x": _with(pdata={"x": np.arange(3.0)}),
    "bool": _with(pdata={"flag": np.array([True, False, True])}),
    "complex": _with(pdata={"c": np.arange(3, dtype=np.complex128)}),
    "strings": _with(pdata={"s": np.array(["a", "b", "c"])}),
    "int16-data": _with(pdata={"s": np.arange(3, dtype=np.int16)}),  # meshio's ASCII reader does not know "int16"
    "float16": _with(pdata={"s": np.arange(3, dtype=np.float16)}),
    "big-endian": _with(pdata={"s": np.arange(3, dtype=">f8")}),
    "short-data": _with(pdata={"s": np.arange(2.0)}),
}
OBJ_DECLINES = {
    "normals": _with(pdata={"obj:vn": np.eye(3)}),
    "texture-coordinates": _with(pdata={"obj:vt": np.eye(3)[:, :2].copy()}),
    "overflowing-index": _with(tris=np.array([[0, 1, np.iinfo(np.int64).max]])),
    "overflowing-int32-index": _with(tris=np.array([[0, 1, np.iinfo(np.int32).max]], dtype=np.int32)),
}


def _decline_cases():
    for fmt, binary in TEXT_WRITERS:
        extra = PLY_TEXT_DECLINES if fmt == "ply" else OBJ_DECLINES if fmt == "obj" else {}
        for name, case in {**TEXT_DECLINES, **extra}.items():
            tris = case["tris"]
            if fmt == "ply" and name != "int64-indices":
                tris = tris.astype(np.int32) if tris.dtype == np.int64 else tris
            yield pytest.param(fmt, binary, case["pts"], tris, case["pdata"], id=f"{fmt}-{name}")


@pytest.mark.parametrize("fmt,binary,pts,tris,pdata", list(_decline_cases()))
def test_fast_text_writers_decline_what_they_do_not_write_like_meshio(tmp_path, fmt, binary, pts, tris, pdata):
    path = tmp_path / f"t.{fmt}"
    assert not formats.write(path, fmt, pts, tris, pdata, binary=binary)
    assert not path.exists()


@pytest.mark.parametrize("fmt,binary", TEXT_WRITERS, ids=TEXT_IDS)
def test_declined_text_writes_go_to_meshio(tmp_path, fmt, binary):
    """Through write_mesh, a declined write is meshio's (its comment line), the others are ours."""
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    write_mesh(tmp_path / f"a.{fmt}", pts, [[0, 1, 2]], binary=binary)
    assert b"written by delcheck" in (tmp_path / f"a.{fmt}").read_bytes()[:100]
    pts[1, 0] = np.inf
    try:
        write_mesh(tmp_path / f"b.{fmt}", pts, [[0, 1, 2]], binary=binary)
    except Exception:  # noqa: BLE001 - whatever meshio and the read-back make of it
        return
    assert b"meshio" in (tmp_path / f"b.{fmt}").read_bytes()[:100]


# ---------------------------------------------------------------------------
# Property tests

# Decimal text as people and programs write it, and the float64 edge cases.
_special = st.sampled_from(
    [
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        2.2250738585072014e-308,
        1.7976931348623157e308,
        1e-300,
        1e300,
        0.1,
        1 / 3,
        2.0**53 + 1,
        9007199254740993.0,
    ]
)
_floats = st.one_of(
    _special,
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(min_value=-1e6, max_value=1e6, allow_nan=False),
)


@st.composite
def number_text(draw):
    """A decimal token Python's float() accepts, made of digits, signs, '.', 'e'."""
    kind = draw(st.integers(0, 4))
    if kind == 0:
        return repr(draw(_floats))
    if kind == 1:
        return f"{draw(_floats):.{draw(st.integers(0, 25))}e}"
    if kind == 2:
        return f"{draw(_floats):.{draw(st.integers(1, 25))}g}"
    sign = draw(st.sampled_from(["", "+", "-"]))
    whole = draw(st.text("0123456789", max_size=30))
    frac = draw(st.text("0123456789", max_size=30))
    if not whole and not frac:
        whole = "0"
    mant = whole + ("." + frac if frac or draw(st.booleans()) else "")
    if kind == 4:
        mant += (
            draw(st.sampled_from(["e", "E"])) + draw(st.sampled_from(["", "+", "-"])) + str(draw(st.integers(0, 400)))
        )
    return sign + mant


_space = st.sampled_from([" ", "  ", "\t", " \t "])


@settings(max_examples=60)
@given(st.data())
def test_obj_floats_bit_identical_to_python_float(tmp_path_factory, data):
    dim = data.draw(st.sampled_from([2, 3]))
    n = data.draw(st.integers(3, 12))
    coords = [[data.draw(number_text()) for _ in range(dim)] for _ in range(n)]
    newline = data.draw(st.sampled_from(["\n", "\r\n"]))
    lines = []
    for row in coords:
        lines.append(
            data.draw(st.sampled_from(["", " ", "\t"]))
            + "v"
            + "".join(data.draw(_space) + c for c in row)
            + data.draw(st.sampled_from(["", " ", "\t "]))
        )
        if data.draw(st.booleans()):
            lines.append(data.draw(st.sampled_from(["# note", "", "s 1", "g part", "o x", "usemtl m"])))
    faces = data.draw(st.lists(st.lists(st.integers(-n, n).filter(bool), min_size=3, max_size=5), max_size=8))
    style = data.draw(st.sampled_from(["{}", "{}/1", "{}//1", "{}/1/1"]))
    lines += ["f " + " ".join(style.format(i) for i in face) for face in faces]
    path = tmp_path_factory.mktemp("obj") / "h.obj"
    path.write_bytes(newline.join(lines).encode() + data.draw(st.sampled_from([b"", newline.encode()])))
    fast = check_equal(path, "obj")
    expected = np.array([[float(c) for c in row] for row in coords])
    assert np.array_equal(bits(fast.points), bits(expected))


@settings(max_examples=40)
@given(st.data())
def test_off_and_ascii_ply_floats_bit_identical(tmp_path_factory, data):
    n = data.draw(st.integers(3, 10))
    coords = [[data.draw(number_text()) for _ in range(3)] for _ in range(n)]
    tris = data.draw(st.lists(st.lists(st.integers(0, n - 1), min_size=3, max_size=3), max_size=6))
    expected = np.array([[float(c) for c in row] for row in coords])
    d = tmp_path_factory.mktemp("txt")
    off = "OFF\n# c\n" + f"{n} {len(tris)} 0\n" + "\n".join(" ".join(r) for r in coords) + "\n"
    off += "".join(f"3 {a} {b} {c}\n" for a, b, c in tris)
    if any(".e" in c.lower() for row in coords for c in row):  # numpy.fromfile, meshio's OFF parser, rejects "1.e5"
        check_declined(write(d, "h.off", off), "off")
    else:
        m = check_equal(write(d, "h.off", off), "off")
        assert np.array_equal(bits(m.points), bits(expected))
    ply = f"ply\nformat ascii 1.0\nelement vertex {n}\nproperty double x\nproperty double y\nproperty double z\n"
    ply += f"element face {len(tris)}\nproperty list uchar int vertex_indices\nend_header\n"
    ply += "\n".join(data.draw(st.sampled_from(["", " "])) + data.draw(_space).join(r) for r in coords) + "\n"
    ply += "".join(f"3 {a} {b} {c}\n" for a, b, c in tris)
    m = check_equal(write(d, "h.ply", ply), "ply")
    assert np.array_equal(bits(m.points), bits(expected))


@settings(max_examples=40)
@given(st.data())
def test_binary_ply_random_layouts(tmp_path_factory, data):
    enc = data.draw(st.sampled_from(ENCODINGS[1:]))
    n = data.draw(st.integers(1, 12))
    coord_type = data.draw(st.sampled_from(["float", "double", "int", "float32"]))
    dt = np.dtype(PLY_TYPES[coord_type])
    if dt.kind == "f":
        values = _floats if dt.itemsize == 8 else st.floats(width=32, allow_nan=False, allow_infinity=False)
        xyz = data.draw(st.lists(st.lists(values, min_size=3, max_size=3), min_size=n, max_size=n))
    else:
        xyz = data.draw(
            st.lists(st.lists(st.integers(-(2**31), 2**31 - 1), min_size=3, max_size=3), min_size=n, max_size=n)
        )
    cols = [np.array([r[i] for r in xyz], dtype=dt) for i in range(3)]
    props = [(coord_type, "x"), (coord_type, "y"), (coord_type, "z")]
    for i in range(data.draw(st.integers(0, 3))):
        t = data.draw(st.sampled_from(["uchar", "int", "float", "double", "uint16"]))
        props.insert(data.draw(st.integers(0, len(props))), (t, f"p{i}"))
        cols.insert(props.index((t, f"p{i}")), np.arange(n).astype(PLY_TYPES[t]))
    faces = data.draw(st.lists(st.lists(st.integers(0, n - 1), min_size=1, max_size=6), max_size=10))
    count_type = data.draw(st.sampled_from(["uchar", "uint8", "int", "uint"]))
    index_type = data.draw(st.sampled_from(["int", "uint", "int32", "uint32"]))
    path = write(tmp_path_factory.mktemp("ply"), "h.ply", ply_bytes(enc, props, cols, faces, count_type, index_type))
    check_equal(path, "ply")


@settings(max_examples=30)
@given(st.data())
def test_write_mesh_round_trip(tmp_path_factory, data):
    n = data.draw(st.integers(3, 30))
    dim = data.draw(st.sampled_from([2, 3]))
    pts = np.array(data.draw(st.lists(st.lists(_floats, min_size=dim, max_size=dim), min_size=n, max_size=n)))
    tris = np.array(
        data.draw(st.lists(st.lists(st.integers(0, n - 1), min_size=3, max_size=3), max_size=20)), dtype=np.int64
    ).reshape(-1, 3)
    h = np.array(data.draw(st.lists(_floats, min_size=n, max_size=n)))
    d = tmp_path_factory.mktemp("rt")
    fast, slow = write_both(d, pts, tris, {"h": h})
    assert _stamp_free(fast.read_bytes()) == _stamp_free(slow.read_bytes())
    padded = np.column_stack([pts, np.zeros(n)]) if dim == 2 else pts
    for path in (fast, slow):
        m = check_equal(path, "ply")  # meshio writer -> fast reader, and fast writer -> both readers
        assert np.array_equal(bits(m.points), bits(padded)) and np.array_equal(m.triangles, tris)
        assert np.array_equal(bits(m.point_data["h"]), bits(h))
    # the text formats: the fast writers give meshio's bytes, and write_mesh's files (the fast
    # writers') read back bit for bit through both readers
    for fmt, binary in TEXT_WRITERS:
        write_text_both(d, fmt, binary, pts, tris, {"h": h})
        path = d / f"m.{fmt}"
        write_mesh(path, pts, tris, point_data={"h": h}, binary=binary)
        assert b"written by delcheck" in path.read_bytes()[:100]
        m = check_equal(path, fmt)
        assert np.array_equal(bits(m.points), bits(padded)) and np.array_equal(m.triangles, tris)
        if fmt == "ply":
            assert np.array_equal(bits(m.point_data["h"]), bits(h))


@pytest.mark.parametrize("with_data", [False, True])
def test_fast_ply_writer_in_blocks_matches_meshio_bytes(tmp_path, monkeypatch, with_data):
    """The binary writer goes through a small buffer in blocks: every block boundary lands right."""
    from delcheck.formats import ply

    monkeypatch.setattr(ply, "_WRITE_ROWS", 7)  # 50 points, 80 faces: blocks of 7 and a short last one
    rng = np.random.default_rng(4)
    pts = rng.standard_normal((50, 3))
    tris = rng.integers(0, 50, (80, 3))
    pdata = {"h": rng.standard_normal(50), "k": np.arange(50, dtype=np.int32)} if with_data else None
    fast, slow = write_both(tmp_path, pts, tris, pdata)
    assert _stamp_free(fast.read_bytes()) == _stamp_free(slow.read_bytes())
    # points that are not C-contiguous take the buffered path too
    fast2, _ = write_both(tmp_path, np.asfortranarray(pts), tris, pdata, name="f")
    assert _stamp_free(fast2.read_bytes()) == _stamp_free(slow.read_bytes())


def test_binary_ply_writer_declines_int16_point_data(tmp_path):
    """No PLY reader here reads binary int16 back (meshio's has no 16-bit signed type): not written fast."""
    from delcheck.errors import InternalError
    from delcheck.io import write_mesh

    pts = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    tris = np.array([[0, 1, 2]], dtype=np.int32)
    target = tmp_path / "m.ply"
    assert not formats.write(target, "ply", pts, tris, {"h": np.arange(3, dtype=np.int16)})
    assert not target.exists()
    # meshio then writes it, and the read-back refuses the file: nothing is written
    with pytest.raises(InternalError, match="does not read back"):
        write_mesh(target, pts, tris, point_data={"h": np.arange(3, dtype=np.int16)})
    assert list(tmp_path.iterdir()) == []
