"""delcheck.distributed on S3: meshes in a real S3 API (moto's server on 127.0.0.1), read through s3fs.

The workers read the row ranges from the bucket; the reference is the
in-memory verify of the same mesh (:func:`~delcheck.files.verify_file` of a
local copy of the PLY, :func:`delcheck.check.verify` of the .npy arrays).
The command line gets the endpoint from fsspec's configuration
(``FSSPEC_S3_ENDPOINT_URL``) and the credentials from the AWS environment,
as a user's shell would give them.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

import meshgen
import numpy as np
import pytest

pytest.importorskip("distributed")
s3fs = pytest.importorskip("s3fs")
moto_server = pytest.importorskip("moto.server")

from click.testing import CliRunner  # noqa: E402

from delcheck.check import verify as verify_in_memory  # noqa: E402
from delcheck.cli import main  # noqa: E402
from delcheck.distributed import verify  # noqa: E402
from delcheck.files import verify_file  # noqa: E402
from delcheck.formats.ply import write_binary  # noqa: E402

BUCKET = "meshes"
CREDENTIALS = {"key": "testing", "secret": "testing"}
SMALL = {"points_per_partition": 90, "triangles_per_partition": 120, "lines_per_partition": 2, "points_per_bucket": 150}


@pytest.fixture(scope="module")
def endpoint():
    server = moto_server.ThreadedMotoServer(ip_address="127.0.0.1", port=0, verbose=False)
    server.start()
    try:
        host, port = server.get_host_and_port()
        yield f"http://{host}:{port}"
    finally:
        server.stop()


@pytest.fixture(scope="module")
def meshes(endpoint, tmp_path_factory):
    """A height-field PLY and a constrained .npy directory, local and in the bucket; their local paths."""
    local = tmp_path_factory.mktemp("meshes")
    pts, tris = meshgen.terrain(400, 5)
    tris = meshgen.perturbed(pts[:, :2], tris, 6, 1)
    ply = local / "terrain.ply"
    write_binary(ply, pts, tris.astype(np.int32), {"h": np.arange(len(pts), dtype=np.float32)})
    seg_pts, seg_tris, segments = meshgen.square_with_segments(3, n=60)
    seg_tris = meshgen.perturbed(seg_pts, seg_tris, 5, 4, fixed=segments)
    seg_tris[::4] = seg_tris[::4, ::-1]  # clockwise: a reoriented_triangles finding
    npy = local / "segments"
    npy.mkdir()
    np.save(npy / "points.npy", seg_pts)
    np.save(npy / "triangles.npy", seg_tris)
    np.save(npy / "lines.npy", np.asarray(segments))
    fs = s3fs.S3FileSystem(endpoint_url=endpoint, skip_instance_cache=True, **CREDENTIALS)
    fs.mkdir(BUCKET)
    fs.put_file(str(ply), f"{BUCKET}/terrain.ply")
    for name in ("points.npy", "triangles.npy", "lines.npy"):
        fs.put_file(str(npy / name), f"{BUCKET}/segments/{name}")
    return {"ply": ply, "npy": npy}


@pytest.fixture(scope="module")
def client():
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=1,
            threads_per_worker=2,
            processes=False,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": ":0"},
        ) as cluster,
        Client(cluster) as c,
    ):
        yield c


def _without_seconds(report: dict) -> dict:
    return {k: v for k, v in report.items() if k != "seconds"}


def test_ply_in_a_bucket_equals_verify_file(endpoint, meshes, client):
    url = f"s3://{BUCKET}/terrain.ply"
    report = verify(url, client, storage_options={"endpoint_url": endpoint, **CREDENTIALS}, **SMALL).to_dict()
    expected = verify_file(str(meshes["ply"])).to_dict()
    assert report["file"] == url
    expected["file"] = url
    assert _without_seconds(report) == _without_seconds(expected)
    assert report["projection"] == "height_field" and report["non_delaunay_edges"]


def test_npy_directory_in_a_bucket_equals_verify(endpoint, meshes, client):
    url = f"s3://{BUCKET}/segments"
    options = {"endpoint_url": endpoint, **CREDENTIALS}
    report = verify(url, client, mode="constrained", storage_options=options, **SMALL).to_dict()
    d = meshes["npy"]
    expected = verify_in_memory(
        np.load(d / "points.npy"), np.load(d / "triangles.npy"), np.load(d / "lines.npy"), mode="constrained", file=url
    ).to_dict()
    assert _without_seconds(report) == _without_seconds(expected)
    assert report["non_delaunay_edges"] and report["constrained_edges"] == 2  # the two interior segments, fixed


def _cli(endpoint, *args, **env):
    """``python -m delcheck verify ARGS`` with the endpoint in fsspec's configuration, credentials as AWS's."""
    environment = {
        **os.environ,
        "FSSPEC_S3_ENDPOINT_URL": endpoint,
        "AWS_ACCESS_KEY_ID": CREDENTIALS["key"],
        "AWS_SECRET_ACCESS_KEY": CREDENTIALS["secret"],
        **env,
    }
    command = [sys.executable, "-m", "delcheck", "verify", *args]
    return subprocess.run(command, capture_output=True, text=True, env=environment, timeout=120)


def test_cli_reads_a_bucket_with_fsspec_configuration(endpoint, meshes):
    url = f"s3://{BUCKET}/terrain.ply"
    result = _cli(endpoint, "--workers", "1", "--format", "json", url)
    local = CliRunner().invoke(main, ["verify", "--format", "json", str(meshes["ply"])])
    assert result.returncode == local.exit_code == 1, result.stderr
    got, expected = json.loads(result.stdout), json.loads(local.output)
    assert got["file"] == url
    expected["file"] = url
    assert _without_seconds(got) == _without_seconds(expected)


def test_cli_reads_an_npy_directory_in_a_bucket_with_its_per_file_settings(endpoint, meshes, tmp_path):
    """A per-file table whose glob names the URL: constrained, and a finding ignored on the cluster too."""
    url = f"s3://{BUCKET}/segments"
    config = tmp_path / "delcheck.toml"
    config.write_text(f'[per-file."s3://{BUCKET}/*"]\nconstrained = true\nignore = ["reoriented_triangles"]\n')
    result = _cli(endpoint, "--workers", "1", "--config", str(config), "--format", "json", url)
    d = meshes["npy"]
    expected = verify_in_memory(
        np.load(d / "points.npy"), np.load(d / "triangles.npy"), np.load(d / "lines.npy"), mode="constrained", file=url
    )
    assert result.returncode == expected.exit_code == 1, result.stderr
    expected_doc = json.loads(json.dumps(expected.to_dict()))
    assert [f["code"] for f in expected_doc["findings"]] == ["reoriented_triangles"]
    expected_doc["findings"] = []
    assert _without_seconds(json.loads(result.stdout)) == _without_seconds(expected_doc)


def test_cli_unreadable_urls_are_one_line_each(endpoint, meshes):
    """A missing key and an unknown protocol: one stderr line naming each URL, exit 2, nothing on stdout."""
    missing, unknown = f"s3://{BUCKET}/missing.ply", "nosuchfs://host/terrain.ply"
    result = _cli(endpoint, "--workers", "1", missing, unknown)
    assert result.returncode == 2 and result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 2, result.stderr
    assert lines[0] == f"delcheck: {missing}: no such file"
    assert lines[1].startswith(f"delcheck: {unknown}: ") and "nosuchfs" in lines[1][len(unknown) + 12 :]


def test_cli_without_s3fs_names_it(endpoint, meshes, tmp_path):
    """s3fs not installed (hidden from the child): one stderr line, exit 2."""
    hide = tmp_path / "hide"
    (hide / "s3fs").mkdir(parents=True)
    (hide / "s3fs" / "__init__.py").write_text("raise ImportError('hidden by the test')\n")
    url = f"s3://{BUCKET}/terrain.ply"
    result = _cli(
        endpoint,
        "--workers",
        "1",
        url,
        PYTHONPATH=os.pathsep.join([str(hide), os.environ.get("PYTHONPATH", "")]),
    )
    assert result.returncode == 2 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and result.stderr.startswith(f"delcheck: {url}: ")
    assert "s3fs" in result.stderr


def test_cli_without_credentials_is_a_read_error(endpoint, meshes, tmp_path):
    """No AWS credentials anywhere: the bucket cannot be read, which is exit 2 and one line, not an internal error."""
    url = f"s3://{BUCKET}/segments"
    environment = {k: v for k, v in os.environ.items() if not k.startswith("AWS_")}
    environment.update(
        FSSPEC_S3_ENDPOINT_URL=endpoint,
        HOME=str(tmp_path),  # no ~/.aws
        AWS_CONFIG_FILE=str(tmp_path / "none"),
        AWS_SHARED_CREDENTIALS_FILE=str(tmp_path / "none"),
        AWS_EC2_METADATA_DISABLED="true",  # nor an instance role
    )
    command = [sys.executable, "-m", "delcheck", "verify", "--workers", "1", url]
    result = subprocess.run(command, capture_output=True, text=True, env=environment, timeout=120)
    assert result.stdout == "" and result.stderr.count("\n") == 1 and result.stderr.startswith(f"delcheck: {url}: ")
    assert result.returncode == 2, result.stderr
