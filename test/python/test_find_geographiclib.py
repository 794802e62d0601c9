"""cmake/FindGeographicLib.cmake finds the library under both names: libGeographicLib (GeographicLib >= 2.0,
Debian 12) and libGeographic (< 2.0, Ubuntu 20.04 / 22.04), with its include dir, version and imported target."""
import os
import shutil
import subprocess

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.realpath(__file__))))
PROJECT = """cmake_minimum_required(VERSION 3.16)
project(find_geographiclib NONE)
list(APPEND CMAKE_MODULE_PATH "%s/cmake")
find_package(GeographicLib REQUIRED)
get_target_property(location GeographicLib::GeographicLib IMPORTED_LOCATION)
get_target_property(includes GeographicLib::GeographicLib INTERFACE_INCLUDE_DIRECTORIES)
message(STATUS "RESULT|${GeographicLib_LIBRARIES}|${GeographicLib_INCLUDE_DIRS}|${GeographicLib_VERSION}|${location}|${includes}")
"""


def configure(tmp_path, root):
    """Configures the probe project with every search confined to `root` (a fake system prefix)."""
    src = tmp_path / "src"
    src.mkdir()
    (src / "CMakeLists.txt").write_text(PROJECT % REPO)
    p = subprocess.run(["cmake", "-S", str(src), "-B", str(tmp_path / "build"), "-DCMAKE_FIND_ROOT_PATH=%s" % root,
                        "-DCMAKE_FIND_ROOT_PATH_MODE_LIBRARY=ONLY", "-DCMAKE_FIND_ROOT_PATH_MODE_INCLUDE=ONLY"],
                       capture_output=True, text=True, timeout=120)
    return p


def fake_prefix(tmp_path, library, version):
    root = tmp_path / "root"
    (root / "usr/include/GeographicLib").mkdir(parents=True)
    (root / "usr/include/GeographicLib/Config.h").write_text(
        '#define GEOGRAPHICLIB_VERSION_STRING "%s"\n#define GEOGRAPHICLIB_VERSION_MAJOR 1\n' % version)
    (root / "usr/lib").mkdir(parents=True)
    (root / "usr/lib" / library).write_bytes(b"")
    return root


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake not installed")
@pytest.mark.parametrize("library,version", [("libGeographic.so", "1.50.1"), ("libGeographicLib.so", "2.1.2")])
def test_both_library_names(tmp_path, library, version):
    root = fake_prefix(tmp_path, library, version)
    p = configure(tmp_path, root)
    assert p.returncode == 0, p.stdout + p.stderr
    line = next(l for l in p.stdout.splitlines() if "RESULT|" in l)
    libs, includes, found_version, location, target_includes = line.split("RESULT|")[1].split("|")
    assert libs == location == str(root / "usr/lib" / library)
    assert includes == target_includes == str(root / "usr/include")
    assert found_version == version


@pytest.mark.skipif(shutil.which("cmake") is None, reason="cmake not installed")
def test_missing_library_fails_with_the_name(tmp_path):
    root = tmp_path / "empty"
    root.mkdir()
    p = configure(tmp_path, root)
    assert p.returncode != 0
    assert "GeographicLib" in p.stdout + p.stderr
