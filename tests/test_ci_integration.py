"""delcheck in CI: the pre-commit hooks, the GitHub Action, docs/ci.md's recipes, and the small conventions."""

import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import meshgen
import pytest
from click.testing import CliRunner

import delcheck
from delcheck.cli import main

ROOT = Path(__file__).resolve().parents[1]
SRC = Path(delcheck.__file__).resolve().parents[1]  # the delcheck under test
yaml = pytest.importorskip("yaml")


def run(*args, env=None, color=False):
    result = CliRunner(env=env).invoke(main, list(map(str, args)), catch_exceptions=False, color=color)
    return result.exit_code, result.stdout, result.stderr


@pytest.fixture
def meshes(tmp_path):
    pts, tris = meshgen.random_delaunay(30, seed=21)
    good = meshgen.write(tmp_path / "good.obj", pts, tris, "obj")
    bad = meshgen.write(tmp_path / "bad.obj", pts, meshgen.perturbed(pts, tris, 3, seed=21), "obj")
    return good, bad


@pytest.fixture
def delcheck_on_path(tmp_path):
    """A directory holding a ``delcheck`` command that runs the delcheck under test, for shell steps."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    shim = bin_dir / "delcheck"
    shim.write_text(f'#!/bin/sh\nPYTHONPATH="{SRC}" exec "{sys.executable}" -m delcheck "$@"\n')
    shim.chmod(0o755)
    return bin_dir


def shell(script: str, *, cwd, env_extra: dict, bin_dir: Path):
    env = {k: v for k, v in os.environ.items() if k != "GITHUB_ACTIONS"}
    env.update({**env_extra, "PATH": f"{bin_dir}{os.pathsep}{os.environ['PATH']}"})
    return subprocess.run(["bash", "-e", "-c", script], cwd=cwd, env=env, capture_output=True, text=True, timeout=120)


# ---------------------------------------------------------------------------
# .pre-commit-hooks.yaml

HOOKS = yaml.safe_load((ROOT / ".pre-commit-hooks.yaml").read_text())
# meshio reads these too, but they name too many other files for a hook to take them.
NOT_HOOKED = {".svg", ".xml", ".dat"}


def test_hooks_entry_and_the_mesh_extensions_meshio_reads():
    import meshio._helpers

    by_id = {hook["id"]: hook for hook in HOOKS}
    assert by_id["delcheck"]["entry"] == "delcheck verify"
    assert by_id["delcheck-constrained"]["entry"] == "delcheck verify --constrained"
    for hook in HOOKS:
        assert hook["language"] == "python" and "args" in hook
        pattern = re.compile(hook["files"])
        extensions = set(meshio._helpers.extension_to_filetypes)
        for ext in extensions - NOT_HOOKED:
            assert pattern.search(f"meshes/a{ext}") and pattern.search(f"A{ext.upper()}"), ext
        for name in ("a.svg", "a.xml", "a.dat", "a.py", "objects.txt", "a.obj.bak"):
            assert not pattern.search(name), name


@pytest.mark.network
@pytest.mark.skipif(shutil.which("git") is None, reason="needs git")
def test_pre_commit_try_repo_fails_a_non_delaunay_mesh_and_passes_a_delaunay_one(tmp_path, meshes):
    """`pre-commit try-repo` against a snapshot of this repository, in a temporary git repository.

    pre-commit pip-installs the snapshot (numpy, meshio, ...) into an
    environment of its own once, from the package index: 18 s on an idle
    2-core machine, 160 s with load 8 on it (about 40 s of CPU). Both runs share it
    through one PRE_COMMIT_HOME. Marked ``network``: left out of a plain
    ``pytest``, run by ``.ci/run`` (``pytest -m network``).
    """
    pytest.importorskip("pre_commit")
    project = tmp_path / "project"
    project.mkdir()
    for name in ("pyproject.toml", "README.md", ".pre-commit-hooks.yaml"):
        shutil.copy(ROOT / name, project / name)
    shutil.copytree(
        SRC / "delcheck", project / "src" / "delcheck", ignore=shutil.ignore_patterns("__pycache__", "*.pyc", "*.so")
    )
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    # PIP_NO_COMPILE: pip's byte-compiling of numpy, meshio, ... is most of the install's CPU time.
    env = {
        **os.environ,
        "PRE_COMMIT_HOME": str(tmp_path / "pre-commit-home"),
        "GIT_CONFIG_NOSYSTEM": "1",
        "PIP_NO_COMPILE": "1",
    }
    env.pop("GITHUB_ACTIONS", None)
    env.pop("PYTHONPATH", None)
    for cmd in (["init", "-q"], ["add", "-A"], ["commit", "-q", "-m", "snapshot"]):
        subprocess.run(git + cmd, cwd=project, check=True, env=env)
    work = tmp_path / "work"
    work.mkdir()
    subprocess.run(git + ["init", "-q"], cwd=work, check=True, env=env)
    good, bad = meshes
    shutil.copy(good, work / "good.obj")
    shutil.copy(bad, work / "bad.obj")
    subprocess.run(git + ["add", "good.obj", "bad.obj"], cwd=work, check=True, env=env)

    def try_repo(*files):
        return subprocess.run(
            [sys.executable, "-m", "pre_commit", "try-repo", str(project), "delcheck", "--files", *files],
            cwd=work,
            env=env,
            capture_output=True,
            text=True,
            timeout=900,
        )

    passed = try_repo("good.obj")
    assert passed.returncode == 0, passed.stdout + passed.stderr
    assert re.search(r"delcheck .*Passed", passed.stdout)
    failed = try_repo("good.obj", "bad.obj")
    assert failed.returncode == 1, failed.stdout + failed.stderr
    assert re.search(r"delcheck .*Failed", failed.stdout) and "exit code: 1" in failed.stdout
    assert "bad.obj: NOT DELAUNAY" in failed.stdout


# ---------------------------------------------------------------------------
# action.yml

ACTION = yaml.safe_load((ROOT / "action.yml").read_text())


def test_action_is_composite_with_files_and_args():
    assert ACTION["runs"]["using"] == "composite"
    assert ACTION["inputs"]["files"]["required"] is True
    assert set(ACTION["inputs"]) == {"files", "args", "package"}
    for step in ACTION["runs"]["steps"]:
        assert step["shell"] == "bash" and "${{" not in step["run"]  # inputs only through the environment


def _step_env(step, inputs):
    """A step's env with the ``${{ inputs.X }}`` expressions GitHub would substitute."""
    env = {}
    for key, value in step.get("env", {}).items():
        env[key] = re.sub(r"\$\{\{\s*inputs\.(\w+)\s*\}\}", lambda m: inputs.get(m.group(1), ""), value)
    return env


def test_action_verify_step_in_a_plain_shell(tmp_path, meshes, delcheck_on_path):
    install, verify = ACTION["runs"]["steps"]
    good, bad = meshes
    (tmp_path / "meshes").mkdir()
    shutil.copy(good, tmp_path / "meshes" / "good one.obj")  # a space: one file, not two words
    inputs = {"files": "meshes/*.obj", "args": "--min-angle 0.001"}
    done = shell(verify["run"], cwd=tmp_path, env_extra=_step_env(verify, inputs), bin_dir=delcheck_on_path)
    assert done.returncode == 0, done.stderr
    assert (
        done.stdout.strip()
        == "meshes/good one.obj: DELAUNAY: 0 non-Delaunay edges of " + done.stdout.split(" of ")[1].strip()
    )
    shutil.copy(bad, tmp_path / "meshes" / "bad.obj")
    done = shell(verify["run"], cwd=tmp_path, env_extra=_step_env(verify, inputs), bin_dir=delcheck_on_path)
    assert done.returncode == 1
    assert "::error file=meshes/bad.obj,title=delcheck non-Delaunay edge::" in done.stdout


def test_action_install_step_in_a_plain_shell(tmp_path):
    """The install step's command line, with a ``python`` that records its arguments instead of installing."""
    install = ACTION["runs"]["steps"][0]
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "python").write_text('#!/bin/sh\nprintf "%s\\n" "$@" > "$RECORD"\n')
    (bin_dir / "python").chmod(0o755)
    record = tmp_path / "args"
    action_path = tmp_path / "action checkout"
    for inputs, target in (({}, str(action_path)), ({"package": "delcheck==0.1.0"}, "delcheck==0.1.0")):
        env = {**_step_env(install, inputs), "GITHUB_ACTION_PATH": str(action_path), "RECORD": str(record)}
        done = shell(install["run"], cwd=tmp_path, env_extra=env, bin_dir=bin_dir)
        assert done.returncode == 0, done.stderr
        assert record.read_text().splitlines() == ["-m", "pip", "install", "--disable-pip-version-check", target]


# ---------------------------------------------------------------------------
# docs/ci.md


def _yaml_blocks():
    text = (ROOT / "docs" / "ci.md").read_text()
    return [yaml.safe_load(block) for block in re.findall(r"```yaml\n(.*?)```", text, flags=re.S)]


def _toml_blocks():
    text = (ROOT / "docs" / "ci.md").read_text()
    return re.findall(r"```toml\n(.*?)```", text, flags=re.S)


def test_docs_github_recipe_uses_the_actions_inputs():
    workflow = next(b for b in _yaml_blocks() if isinstance(b, dict) and "jobs" in b)
    (step,) = [s for s in workflow["jobs"]["delcheck"]["steps"] if "delcheck" in s.get("uses", "")]
    assert set(step["with"]) <= set(ACTION["inputs"]) and "files" in step["with"]


def test_docs_pre_commit_recipe_names_a_hook(tmp_path):
    config = next(b for b in _yaml_blocks() if isinstance(b, dict) and "repos" in b)
    ids = {hook["id"] for hook in HOOKS}
    for hook in config["repos"][0]["hooks"]:
        assert hook["id"] in ids
    pytest.importorskip("pre_commit")
    (tmp_path / ".pre-commit-config.yaml").write_text(yaml.safe_dump(config))
    done = subprocess.run(
        [sys.executable, "-m", "pre_commit", "validate-config", ".pre-commit-config.yaml"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    done = subprocess.run(
        [sys.executable, "-m", "pre_commit", "validate-manifest", str(ROOT / ".pre-commit-hooks.yaml")],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stdout + done.stderr


def test_docs_gitlab_recipe_writes_a_junit_report(tmp_path, meshes, delcheck_on_path):
    job = next(b for b in _yaml_blocks() if isinstance(b, dict) and "delcheck" in b and "jobs" not in b)["delcheck"]
    good, bad = meshes
    (tmp_path / "meshes").mkdir()
    shutil.copy(good, tmp_path / "meshes" / "good.obj")
    shutil.copy(bad, tmp_path / "meshes" / "bad.obj")
    script = [line for line in job["script"] if not line.startswith("pip install")]
    done = shell("\n".join(script), cwd=tmp_path, env_extra={}, bin_dir=delcheck_on_path)
    assert done.returncode == 1  # the job fails, and the report is there for GitLab
    report = tmp_path / job["artifacts"]["reports"]["junit"]
    suite = ET.parse(report).getroot().find("testsuite")
    assert suite.get("tests") == "2" and suite.get("failures") == "1"


def test_docs_sarif_and_one_step_recipes_run(tmp_path, meshes, delcheck_on_path):
    steps = [s for b in _yaml_blocks() if isinstance(b, list) for s in b if "run" in s]
    assert steps
    good, _ = meshes
    (tmp_path / "meshes").mkdir()
    shutil.copy(good, tmp_path / "meshes" / "good.obj")
    for step in steps:
        script = step["run"].replace("pip install delcheck && ", "")
        done = shell(script, cwd=tmp_path, env_extra={"GITHUB_ACTIONS": "true"}, bin_dir=delcheck_on_path)
        assert done.returncode == 0, done.stderr
    import json

    assert json.loads((tmp_path / "delcheck.sarif").read_text())["version"] == "2.1.0"


def test_docs_configuration_example_is_valid(tmp_path):
    from delcheck.config import load_config

    (block,) = _toml_blocks()
    (tmp_path / "pyproject.toml").write_text(block)
    config = load_config(tmp_path / "pyproject.toml")
    assert config.settings["min-angle"] == 20 and config.per_file[0][0] == "domains/*.msh"


# ---------------------------------------------------------------------------
# --quiet, --color, NO_COLOR, --version, completion


def test_quiet_levels(meshes):
    good, bad = meshes
    code, out, _ = run("verify", good, bad)
    assert len(out.splitlines()) > 4
    code, out, _ = run("verify", "-q", good, bad)
    assert code == 1
    lines = out.splitlines()
    assert len(lines) == 2 and lines[0].startswith(f"{good}: DELAUNAY") and lines[1].startswith(f"{bad}: NOT")
    code, out, _ = run("verify", "-qq", good, bad)
    assert code == 1 and out.splitlines() == lines[1:]
    code, out, _ = run("verify", "-qq", good)
    assert code == 0 and out == ""
    code, out, _ = run("verify", "--format", "github", "-qq", good, bad)
    assert code == 1 and len(out.splitlines()) == 1 and out.startswith(f"{bad}: NOT DELAUNAY")


def test_color_always_never_and_no_color(meshes):
    good, _ = meshes
    escape = "\x1b["
    assert escape in run("verify", "--color", "always", good, color=True)[1]
    assert escape in run("verify", "--color", "always", good, env={"NO_COLOR": "1"}, color=True)[1]
    assert escape not in run("verify", "--color", "never", good, color=True)[1]
    assert escape not in run("verify", good, color=True)[1]  # auto: not a terminal
    # auto on a terminal: coloured, unless NO_COLOR.
    script = (
        "import os, pty, sys\n"
        "pid, fd = pty.fork()\n"
        "if pid == 0:\n"
        "    os.execv(sys.executable, [sys.executable, '-m', 'delcheck', 'verify', sys.argv[1]])\n"
        "out = b''\n"
        "while True:\n"
        "    try:\n"
        "        chunk = os.read(fd, 65536)\n"
        "    except OSError:\n"
        "        break\n"
        "    if not chunk:\n"
        "        break\n"
        "    out += chunk\n"
        "os.waitpid(pid, 0)\n"
        "sys.stdout.write(repr(out))\n"
    )
    env = {**os.environ, "PYTHONPATH": str(SRC)}
    env.pop("NO_COLOR", None)
    tty = subprocess.run([sys.executable, "-c", script, str(good)], env=env, capture_output=True, text=True)
    assert "\\x1b[" in tty.stdout
    env["NO_COLOR"] = "1"
    tty = subprocess.run([sys.executable, "-c", script, str(good)], env=env, capture_output=True, text=True)
    assert "DELAUNAY" in tty.stdout and "\\x1b[" not in tty.stdout


def test_version_names_delcheck_and_its_engines():
    from importlib import metadata
    from importlib.util import find_spec

    code, out, _ = run("--version")
    lines = out.splitlines()
    assert code == 0 and lines[0] == f"delcheck {delcheck.__version__}"
    assert lines[1] == f"numpy {metadata.version('numpy')}"
    built = find_spec("delcheck._core") is not None
    assert lines[2].startswith("engine: compiled" if built else "engine: numpy"), lines
    code, out, _ = run("--version", env={"DELCHECK_ENGINE": "numpy"})
    assert code == 0 and "engine: numpy (forced by DELCHECK_ENGINE=numpy)" in out.splitlines()


def test_shell_completion_script_and_completions():
    env = {**os.environ, "PYTHONPATH": str(SRC), "_DELCHECK_COMPLETE": "bash_source"}
    done = subprocess.run(
        [sys.executable, "-c", "from delcheck.cli import entry; entry()"], env=env, capture_output=True, text=True
    )
    assert done.returncode == 0 and "_delcheck_completion" in done.stdout and "complete " in done.stdout
    env.update({"_DELCHECK_COMPLETE": "bash_complete", "COMP_WORDS": "delcheck verify --for", "COMP_CWORD": "2"})
    done = subprocess.run(
        [sys.executable, "-c", "from delcheck.cli import entry; entry()"], env=env, capture_output=True, text=True
    )
    assert "plain,--format" in done.stdout.replace("\n", ",")
