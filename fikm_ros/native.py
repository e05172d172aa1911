"""The cycle's Python compiled to C by mypyc: which modules, their build, and when they are used.

The step's arithmetic is numba's (:mod:`fikm_ros.compiled`); what is left of a cycle is the
Python around it: the inputs' handlers, the loop's bookkeeping, the outputs' values and
replay's compare (issue 25: three quarters of a replayed cycle). mypyc compiles those
modules, as they are, to C extensions; nothing in them changes, and a replay stays bit for
bit what it was. ``make setup`` builds them in place (``fikm native build``, about a
minute, skipped when current). A colcon build installs them as Python: the same
modules, slower; running this module's build in the installed package compiles them there.

An extension module is imported before its ``.py`` beside it, so a compiled module older
than its source would run the old code. :func:`guard` (from ``fikm_ros/__init__.py``, at
the first import) compares the sources with the hash the build wrote; if any differs, or
``FIKM_ROS_NATIVE=0`` is set, every one of them runs from its source, and a warning says
so. All or none: a class compiled by mypyc cannot be subclassed in Python.

No module here may define numba kernels (numba compiles Python functions, which mypyc's are
not): they are in :mod:`fikm_ros.compiled`'s modules, which stay Python.
"""
import hashlib
import importlib.abc
import importlib.machinery
import importlib.util
import os
from pathlib import Path
import sys
from typing import Any, Sequence
import warnings

PACKAGE = Path(__file__).resolve().parent
#: The compiled modules: the cycle's Python, from an input's bytes to replay's compare (named
#: within the package: this module imports none of them).
NATIVE = tuple('fikm_ros.' + name for name in (
    'controller', 'lean_io', 'settle', 'stall', 'states',
    'msgs.cdr', 'msgs.convert', 'msgs.layouts', 'msgs.roles',
    'nodes.diagnostics',
    'record.replay',
    'teleop.clutch', 'teleop.handlers', 'teleop.inputs', 'teleop.joy', 'teleop.motion',
    'teleop.output', 'teleop.session',
))
GROUP = 'fikm_ros._native'  #: mypyc's shared library: fikm_ros/_native__mypyc.*.so
STAMP = PACKAGE / '_native.sha1'  #: the sources' hash, written by the build
ENV = 'FIKM_ROS_NATIVE'  #: '0': run the modules from their sources


def source(module: str, package: Path = PACKAGE) -> Path:
    """Return the source file of one of :data:`NATIVE`."""
    return package.joinpath(*module.split('.')[1:]).with_suffix('.py')


def sources_hash(package: Path = PACKAGE) -> str:
    """Return the hash of :data:`NATIVE`'s sources, in order."""
    h = hashlib.sha1()
    for module in NATIVE:
        h.update(module.encode())
        h.update(source(module, package).read_bytes())
    return h.hexdigest()


def _module(path: Path, package: Path) -> str:
    """Return the module name of an extension file in package."""
    parts = path.relative_to(package.parent).parts
    return '.'.join((*parts[:-1], path.name.split('.', 1)[0]))


def built(package: Path = PACKAGE) -> list[Path]:
    """Return the extension modules in package: what a build left (the shared library too)."""
    suffixes = tuple(importlib.machinery.EXTENSION_SUFFIXES)
    return sorted(p for p in package.rglob('*.so') if p.name.endswith(suffixes))


def current(package: Path = PACKAGE) -> bool:
    """Whether the compiled modules are exactly :data:`NATIVE`'s, built from their sources.

    A module compiled once and then taken off the list is not current: it would run old code.
    """
    stamp = package / STAMP.name
    names = {_module(p, package) for p in built(package)}
    return names == {*NATIVE, GROUP + '__mypyc'} and stamp.exists() and \
        stamp.read_text().strip() == sources_hash(package)


class _FromSource(importlib.abc.MetaPathFinder):
    """Finds the modules compiled in package by their ``.py`` files, ahead of the extensions."""

    def __init__(self, package: Path) -> None:
        self.package = package
        self.names = {_module(p, package) for p in built(package)}

    def find_spec(self, fullname: str, path: Sequence[str] | None,
                  target: Any = None) -> importlib.machinery.ModuleSpec | None:
        if fullname not in self.names:
            return None
        py = source(fullname, self.package)
        return importlib.util.spec_from_file_location(fullname, py) if py.exists() else None


_guarded: list[bool] = []  #: [whether the compiled modules are used], once guard() ran


def guard() -> bool:
    """Use the compiled modules only when current and wanted; return whether they are used.

    Otherwise, where any were built, every one runs from its source, with a warning.
    """
    if _guarded:
        return _guarded[0]
    wanted = os.environ.get(ENV, '1') != '0'
    use = wanted and current()
    if not use and built():
        sys.meta_path.insert(0, _FromSource(PACKAGE))
        if wanted:
            warnings.warn('fikm_ros: the compiled modules are older than their sources: '
                          'running them as Python (make setup, or fikm native build, '
                          'compiles them again)', RuntimeWarning,
                          stacklevel=2)
    _guarded.append(use)
    return use


def active() -> bool:
    """Whether this process runs the compiled modules."""
    return guard()


def build(package: Path = PACKAGE, force: bool = False) -> bool:
    """Compile :data:`NATIVE` in place with mypyc (about a minute); False if already current.

    The C sources and objects go to a temporary directory; the extensions beside the
    sources; then the stamp. Type-checked by the project's mypy.ini where there is one (a
    source tree), else with imports of untyped libraries allowed (an installed package).
    """
    if current(package) and not force:
        return False
    import tempfile

    from mypyc.build import mypycify
    from setuptools import setup
    root, digest = package.parent, sources_hash(package)
    for old in built(package):
        old.unlink()
    here = os.getcwd()
    with tempfile.TemporaryDirectory(prefix='fikm_native_') as work:
        os.chdir(root)
        try:
            paths = [str(source(m, package).relative_to(root)) for m in NATIVE]
            options = ['--config-file', 'mypy.ini'] if (root / 'mypy.ini').exists() else \
                ['--ignore-missing-imports']
            setup(name='fikm_ros_native', script_args=[
                '-q', 'build_ext', '--inplace', '--build-temp', work, '--build-lib', work],
                ext_modules=mypycify([*options, *paths], group_name=GROUP, opt_level='3',
                                     target_dir=work))
        finally:
            os.chdir(here)
    (package / STAMP.name).write_text(digest + '\n')
    return True
