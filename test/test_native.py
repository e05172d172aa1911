"""The cycle's modules compiled by mypyc (fikm_ros.native): used when current, else the sources."""
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys

from fikm_ros import native

ROOT = Path(__file__).resolve().parents[1]
BAG = ROOT / 'bags' / 'arm7_line_5s.mcap'
#: Which file each of the compiled modules came from, whether they are used, and a replay.
PROBE = f"""
import importlib, json, sys
from fikm_ros import native
files = {{m: importlib.import_module(m).__file__ for m in native.NATIVE}}
out = {{'active': native.active(), 'files': files}}
if sys.argv[1:] == ['replay']:
    from fikm_ros.record.bag import read_bag
    from fikm_ros.record.replay import replay
    r = replay(read_bag({str(BAG)!r}))
    out.update(matches=r.matches, compared=r.compared)
print(json.dumps(out))
"""


def probe(path: Path | None = None, replay: bool = True, **env: str) -> tuple[dict, str]:
    """Run PROBE in a new process (the package from path, else this one's); its answer, stderr.

    replay: also replay the golden bag (in a copy, numba would compile the kernels again).
    """
    environ = {k: v for k, v in os.environ.items() if k != native.ENV}
    if path is not None:
        environ['PYTHONPATH'] = str(path)
    argv = [sys.executable, '-c', PROBE, *(['replay'] if replay else [])]
    done = subprocess.run(argv, env={**environ, **env}, cwd=path or ROOT, capture_output=True,
                          text=True, timeout=300, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1]), done.stderr


def extensions(files: dict) -> set[str]:
    """Return the modules of files loaded from an extension (not a .py)."""
    return {m for m, f in files.items() if not f.endswith('.py')}


def test_make_setup_built_them_and_a_process_runs_them_compiled_bit_exact():
    """After make setup every module of the list is compiled, current and used; replay matches."""
    assert native.current(), 'run make setup (fikm native build)'
    got, _ = probe()
    assert got['active'] and extensions(got['files']) == set(native.NATIVE)
    assert got['matches'] and got['compared'] > 800


def test_from_their_sources_on_request_the_same_bits():
    """FIKM_ROS_NATIVE=0 runs the same modules from their .py files: the golden bag matches."""
    got, err = probe(**{native.ENV: '0'})
    assert not got['active'] and extensions(got['files']) == set()
    assert got['matches'] and got['compared'] > 800
    assert 'older than their sources' not in err


def copy_package(tmp_path: Path) -> Path:
    """Return a copy of the package as built (extensions and stamp too) under tmp_path."""
    shutil.copytree(native.PACKAGE, tmp_path / 'fikm_ros',
                    ignore=shutil.ignore_patterns('__pycache__'))
    return tmp_path / 'fikm_ros'


def test_a_source_edited_after_the_build_runs_every_module_from_source(tmp_path):
    """An edit after the build: none of them compiled (all or none), with a warning naming why."""
    package = copy_package(tmp_path)
    assert native.current(package)
    with open(native.source('fikm_ros.teleop.session', package), 'a') as f:
        f.write('# edited\n')
    assert not native.current(package)
    got, err = probe(tmp_path, replay=False)
    assert all(f.startswith(str(package)) for f in got['files'].values())
    assert not got['active'] and extensions(got['files']) == set()
    assert 'compiled modules are older than their sources' in err


def test_an_extension_left_from_an_older_list_is_not_used(tmp_path):
    """A module compiled once, then taken off the list, would run old code: it is not current."""
    package = copy_package(tmp_path)
    left = next(p for p in native.built(package) if p.name.startswith('controller.'))
    shutil.copy(left, package / left.name.replace('controller', 'limits'))  # broken if loaded
    assert not native.current(package)
    got, err = probe(tmp_path, replay=False)
    assert not got['active'] and extensions(got['files']) == set()
    assert 'older than their sources' in err
