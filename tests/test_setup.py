"""tools/setup.sh and tools/mesa-egl.sh on fake layouts: nothing on this machine is checked,
installed or changed. Fake apt-get, sudo, pip and npm record their calls instead of acting."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
MESA = ROOT / "tools" / "mesa-egl.sh"
LIBRARIES = ("libEGL.so.1", "libEGL_mesa.so.0", "dri/swrast_dri.so")
PACKAGES = {"libEGL.so.1": "libegl1", "libEGL_mesa.so.0": "libegl-mesa0",
            "dri/swrast_dri.so": "libgl1-mesa-dri"}

pytestmark = pytest.mark.skipif(shutil.which("bash") is None, reason="needs bash")


def _recorder(folder: Path, name: str, log: Path, output: str = "") -> Path:
    """An executable `name` that appends its arguments to `log` and prints `output`."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    printed = f"cat <<'EOF'\n{output}EOF\n" if output else ""
    path.write_text(f'#!/usr/bin/env bash\necho "{name} $*" >> "{log}"\n{printed}')
    path.chmod(0o755)
    return path


def _layout(root: Path, folder: str, names: tuple[str, ...]) -> Path:
    """A fake library folder under `root` holding empty files of the given names."""
    libdir = root / folder.lstrip("/")
    for name in names:
        (libdir / name).parent.mkdir(parents=True, exist_ok=True)
        (libdir / name).write_bytes(b"")
    return libdir


def _listing(libdir: Path, names: tuple[str, ...]) -> str:
    """`ldconfig -p` text for the shared objects (not the DRI driver) in `libdir`."""
    lines = [f"{len(names)} libs found in cache `/etc/ld.so.cache'"]
    lines += [f"\t{n} (libc6,x86-64) => {libdir / n}" for n in names if "/" not in n]
    return "\n".join(lines) + "\n"


def _run_mesa(tmp_path: Path, *, libdirs: list[Path], listing: str = "", uid: str = "0",
              sudo: bool = False, args: tuple[str, ...] = ()):
    log = tmp_path / "calls.log"
    log.write_text("")
    bin_dir = tmp_path / "bin"
    _recorder(bin_dir, "apt-get", log)
    ldconfig = _recorder(bin_dir, "ldconfig", tmp_path / "ldconfig.log", listing)
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}",
           "CLOUDBAKE_LDCONFIG": str(ldconfig), "CLOUDBAKE_UID": uid,
           "CLOUDBAKE_LIBDIRS": ":".join(str(d) for d in libdirs),
           "CLOUDBAKE_SUDO": str(_recorder(bin_dir, "sudo", log)) if sudo else ""}
    done = subprocess.run(["bash", str(MESA), *args], env=env, capture_output=True, text=True,
                          timeout=60)
    return done, log.read_text().splitlines()


@pytest.mark.parametrize("present", [LIBRARIES, (), ("libEGL.so.1",),
                                     ("libEGL.so.1", "dri/swrast_dri.so")])
def test_check_names_exactly_the_missing_packages(tmp_path, present):
    libdir = _layout(tmp_path / "root", "/usr/lib64", present)
    done, calls = _run_mesa(tmp_path, libdirs=[libdir], args=("--check",))
    assert done.returncode == 0, done.stderr
    expected = [PACKAGES[name] for name in LIBRARIES if name not in present]
    assert done.stdout.split() == expected
    assert calls == []


def test_debian_multiarch_layout_found_through_ldconfig_under_pipefail(tmp_path):
    """Everything under /usr/lib/x86_64-linux-gnu, nothing in /usr/lib/dri (the layout the old
    `ls A B | grep` check got wrong): present, found through the ldconfig listing alone."""
    multiarch = _layout(tmp_path / "root", "/usr/lib/x86_64-linux-gnu", LIBRARIES)
    missing_dir = tmp_path / "root" / "usr" / "lib"  # exists, but holds no dri/ folder
    done, calls = _run_mesa(tmp_path, libdirs=[missing_dir, tmp_path / "nowhere"],
                            listing=_listing(multiarch, LIBRARIES), args=("--check",))
    assert (done.returncode, done.stdout.strip()) == (0, ""), done.stderr


def test_present_libraries_install_nothing_even_without_root(tmp_path):
    libdir = _layout(tmp_path / "root", "/usr/lib", LIBRARIES)
    for uid, sudo in (("0", False), ("1000", False), ("1000", True)):
        done, calls = _run_mesa(tmp_path, libdirs=[libdir], uid=uid, sudo=sudo)
        assert (done.returncode, calls, done.stderr) == (0, [], "")


def test_missing_library_without_root_or_sudo_prints_the_apt_command(tmp_path):
    libdir = _layout(tmp_path / "root", "/usr/lib", ("libEGL.so.1", "dri/swrast_dri.so"))
    done, calls = _run_mesa(tmp_path, libdirs=[libdir], uid="1000", sudo=False)
    assert done.returncode == 1
    assert calls == []
    assert "  apt-get install -y libegl-mesa0\n" in done.stderr


def test_missing_library_as_root_installs_only_it(tmp_path):
    libdir = _layout(tmp_path / "root", "/usr/lib", ("libEGL.so.1", "libEGL_mesa.so.0"))
    done, calls = _run_mesa(tmp_path, libdirs=[libdir], uid="0")
    assert done.returncode == 0, done.stderr
    assert calls == ["apt-get update -qq", "apt-get install -y -qq libgl1-mesa-dri"]


def test_missing_library_with_sudo_installs_through_it(tmp_path):
    done, calls = _run_mesa(tmp_path, libdirs=[], uid="1000", sudo=True)
    assert done.returncode == 0, done.stderr
    assert calls == ["sudo apt-get update -qq",
                     "sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "
                     "libegl1 libegl-mesa0 libgl1-mesa-dri"]


def _fake_checkout(tmp_path: Path, stamped: bool) -> tuple[Path, Path, dict]:
    """A copy of the set-up scripts beside a fake .venv whose python records its calls."""
    repo = tmp_path / "repo"
    (repo / "tools").mkdir(parents=True)
    for name in ("setup.sh", "mesa-egl.sh", "node-tools.sh"):
        shutil.copy(ROOT / "tools" / name, repo / "tools" / name)
    shutil.copy(ROOT / "pyproject.toml", repo / "pyproject.toml")
    log = tmp_path / "calls.log"
    log.write_text("")
    _recorder(repo / ".venv" / "bin", "python", log)
    digest = hashlib.sha256((repo / "pyproject.toml").read_bytes()).hexdigest()[:16]
    if stamped:
        (repo / ".venv" / f".cloudbake-{digest}-test,chart,many,textures").write_text("")
    for package in ("gltf-validator", "pixi.js", "ktx-parse"):  # tools/node-tools.sh's
        (repo / ".cache" / "node" / "node_modules" / package).mkdir(parents=True)
    bin_dir = tmp_path / "bin"
    for tool in ("apt-get", "sudo", "npm"):
        _recorder(bin_dir, tool, log)
    libdir = _layout(tmp_path / "root", "/usr/lib", LIBRARIES)
    env = {**os.environ, "PATH": f"{bin_dir}:{os.environ['PATH']}", "CLOUDBAKE_UID": "1000",
           "CLOUDBAKE_LIBDIRS": str(libdir), "CLOUDBAKE_LDCONFIG": "/nonexistent"}
    return repo, log, env


def test_rerun_with_nothing_to_do_reinstalls_nothing(tmp_path):
    repo, log, env = _fake_checkout(tmp_path, stamped=True)
    done = subprocess.run(["bash", "tools/setup.sh", "--test"], cwd=repo, env=env,
                          capture_output=True, text=True, timeout=60)
    assert (done.returncode, done.stderr) == (0, "")
    assert log.read_text() == ""  # no pip, no apt-get, no sudo, no npm


def test_first_run_installs_into_the_venv(tmp_path):
    """The counterpart: without the stamp the fake venv's pip is asked to install cloudbake."""
    repo, log, env = _fake_checkout(tmp_path, stamped=False)
    done = subprocess.run(["bash", "tools/setup.sh", "--test"], cwd=repo, env=env,
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    calls = log.read_text().splitlines()
    assert calls[-1] == ("python -m pip install -q --disable-pip-version-check "
                         "-e .[test,chart,many,textures]")
    assert not any(c.startswith(("apt-get", "sudo", "npm")) for c in calls)


def test_no_venv_and_no_python_311_is_one_clear_line(tmp_path):
    repo, log, env = _fake_checkout(tmp_path, stamped=False)
    shutil.rmtree(repo / ".venv")
    bin_dir = tmp_path / "only-tools"  # a PATH with the shell's tools and no Python
    bin_dir.mkdir()
    for tool in ("bash", "dirname", "sha256sum", "cut", "id", "cat", "rm", "touch", "env"):
        found = shutil.which(tool)
        if found is None:
            pytest.skip(f"{tool} not found")
        (bin_dir / tool).symlink_to(found)
    done = subprocess.run([str(bin_dir / "bash"), "tools/setup.sh"], cwd=repo,
                          env={**env, "PATH": str(bin_dir)}, capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 1
    assert done.stderr == "setup: cloudbake needs Python >= 3.11\n"
    assert not (repo / ".venv").exists()
