"""The set-up installs every dependency the package.xml files declare: scripts/deps.sh resolves each key through
deps/rosdep.yaml to Debian packages (or the venv's pip), and a key without an entry stops the set-up."""

from __future__ import annotations

import re
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DEPS = ROOT / "scripts" / "deps.sh"
MAP = ROOT / "deps" / "rosdep.yaml"
DEPEND_TAGS = {
    "depend",
    "build_depend",
    "build_export_depend",
    "buildtool_depend",
    "buildtool_export_depend",
    "exec_depend",
    "run_depend",
    "test_depend",
    "doc_depend",
}


def resolve(mode: str, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["bash", str(DEPS), mode, *args], capture_output=True, text=True, timeout=60)


def manifests() -> list[Path]:
    return sorted((ROOT / "src").glob("*/package.xml"))


def declared_keys() -> dict[str, set[str]]:
    """Every dependency key of every package.xml (read with an XML parser, not the resolver's awk)."""
    own = {ET.parse(m).getroot().findtext("name") for m in manifests()}
    keys: dict[str, set[str]] = {}
    for m in manifests():
        for el in ET.parse(m).getroot():
            if el.tag in DEPEND_TAGS and el.text.strip() not in own:
                keys.setdefault(el.text.strip(), set()).add(m.parent.name)
    return keys


def map_entries() -> dict[str, str]:
    entries = {}
    for line in MAP.read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9_.+-]+):\s*(.*)$", line)
        if m:
            entries[m.group(1)] = m.group(2)
    return entries


def test_every_declared_dependency_has_an_entry_in_the_map():
    missing = {k: sorted(pkgs) for k, pkgs in declared_keys().items() if k not in map_entries()}
    assert not missing, f"package.xml dependencies without an entry in deps/rosdep.yaml: {missing}"


def test_the_resolver_lists_every_declared_key():
    done = resolve("keys")
    assert done.returncode == 0, done.stderr
    listed = {line.split("\t")[0] for line in done.stdout.splitlines()}
    assert listed == set(declared_keys())


def test_every_resolved_debian_package_is_installed():
    # After scripts/setup.sh: a name in the map that is not a real package would have failed apt-get here.
    done = resolve("debian")
    assert done.returncode == 0, done.stderr
    packages = done.stdout.split()
    assert "ros-std-msgs" in packages and "ros-geometry-msgs" in packages  # the .msg files generate_messages reads
    status = subprocess.run(
        ["dpkg-query", "-W", "-f", "${db:Status-Status} ${Package}\n", *packages], capture_output=True, text=True
    )
    installed = {line.split()[1] for line in status.stdout.splitlines() if line.startswith("installed ")}
    assert sorted(set(packages) - installed) == []


def test_the_venv_packages_come_from_pip_entries():
    done = resolve("pip")
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["rosbags==0.11.9", "ruff==0.17.7"]  # drum_learning's, the workspace's lint


def test_an_unknown_dependency_names_its_package_xml_and_line():
    fixture = Path(__file__).parent / "fixtures" / "unknown_dep"
    done = resolve("debian", "--src", str(fixture))
    assert done.returncode == 1
    assert done.stdout == ""
    assert re.search(r"pkg_a/package\.xml:10: dependency \"python3-not-a-package\" has no entry", done.stderr)


def test_a_malformed_map_line_is_an_error(tmp_path: Path):
    bad = tmp_path / "rosdep.yaml"
    bad.write_text("drumsim-workspace: {debian: [cmake]}\nroscpp: libroscpp-dev\n")
    done = resolve("debian", "--src", str(Path(__file__).parent / "fixtures" / "unknown_dep"), "--map", str(bad))
    assert done.returncode == 1
    assert "rosdep.yaml:2: roscpp: no [package, ...] list" in done.stderr


@pytest.mark.parametrize("manifest", manifests(), ids=lambda m: m.parent.name)
def test_each_package_xml_parses(manifest: Path):
    assert ET.parse(manifest).getroot().findtext("name") == manifest.parent.name
