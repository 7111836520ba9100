"""numba's disk cache keyed by the content of the sources, for this package and for the
copy of it bundled inside an FMU.

numba's stock cache keys a compiled function by its own file's time stamp only: an edit of
a callee in another module (a kernel inlined into the pair loop) leaves a stale and
possibly crashing entry, and an FMU unzipped into a fresh temporary folder by every new
host process would recompile everything. Two locators replace it:

- :class:`PackageCacheLocator`, for the package's own files: a per-user folder named after
  the digest of the modules its kernels are built from (the same digest is the
  freshness stamp), so that any edit of the compiled code recompiles all of it and every
  checkout or install of the same sources shares one compilation;
- :class:`ContentCacheLocator`, for a bundled copy (``slosh_fmu_bundled_<version>_<hash>``,
  :mod:`slosh_fmu.fmi.bundle`): a per-user folder named after the bundle (its name carries
  the hash of every source), the file's own hash as the stamp.

A folder is made when its sources first compile; folders of either kind not written to
for :data:`MAX_AGE_DAYS` are removed then (:func:`prune_cache`).

This module imports only the standard library and numba: the package's ``__init__``
installs the locators (:func:`install_cache_locator`) before any kernel module loads.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import sys
import time
import warnings
from pathlib import Path

from numba.core import caching as _nb_caching
from numba.misc.appdirs import AppDirs

#: The package's folder (this module lies at its top).
PACKAGE_DIR = Path(__file__).resolve().parent
#: Kernel modules whose import before the locator would leave them on numba's stock cache.
KERNEL_MODULES = ("sph.solver", "sph.pair_loop", "sph.kernels", "mechanics.frame", "sph.surface")

BUNDLE_PREFIX = "slosh_fmu_bundled_"
#: The prefix of every folder in :func:`cache_root`: the package's kernels
#: (``slosh_fmu_<hash>``) and a bundle's (``slosh_fmu_bundled_*``).
PACKAGE_CACHE_PREFIX = "slosh_fmu_"
#: Cache folders not written to for this many days are removed when a new one is made.
MAX_AGE_DAYS = 30
#: The file in an FMU's resources folder that names the bundled package.
BUNDLE_NAME_FILE = "slosh_fmu_bundle.txt"
#: Environment variable that overrides the folder of the content-keyed numba cache.
CACHE_DIR_ENV = "SLOSH_FMU_CACHE_DIR"
#: Environment variable that, set to anything, leaves numba's stock cache in charge.
STOCK_CACHE_ENV = "SLOSH_FMU_STOCK_NUMBA_CACHE"


def cache_root() -> Path:
    """The per-user folder of the content-keyed numba cache: ``$SLOSH_FMU_CACHE_DIR`` if
    set, else ``<user cache dir>/slosh_fmu/numba`` (numba's bundled appdirs; on Linux
    ``~/.cache/slosh_fmu/numba``)."""
    env = os.environ.get(CACHE_DIR_ENV)
    if env:
        return Path(env)
    return Path(AppDirs("slosh_fmu", appauthor=False).user_cache_dir) / "numba"


def bundle_of(py_file: str | os.PathLike) -> str | None:
    """The bundled package (``slosh_fmu_bundled_*`` folder name) that ``py_file`` lies in,
    or None if it lies in none."""
    for parent in Path(py_file).parents:
        if parent.name.startswith(BUNDLE_PREFIX):
            return parent.name
    return None


def _file_digest(path: str) -> str:
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


class ContentCacheLocator(_nb_caching._CacheLocator):
    """numba cache locator for the kernels of a bundled copy of this package.

    Cache folder: ``cache_root() / <bundle name>`` (the name carries the hash of every
    source file of the bundle, so a change anywhere in the package, including a callee in
    another module, gives a fresh folder); freshness stamp: the SHA-256 of the source
    file; disambiguator: the function's first line, as numba's own locators do. Files
    outside a bundle are left to numba's stock locators (``from_function`` returns None).
    """

    _slosh_fmu_locator = True   # marker: install once even if this module is loaded twice

    def __init__(self, py_func, py_file, bundle):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(cache_root() / bundle)
        self._stamp = _file_digest(py_file)

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return self._stamp

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        bundle = bundle_of(py_file)
        if bundle is None or not os.path.isfile(py_file):
            return None
        self = cls(py_func, py_file, bundle)
        try:
            _ensure_folder(Path(self._cache_path))
            self.ensure_cache_path()
        except OSError:
            return None    # not writable: numba's stock locators take over
        return self


_PACKAGE_STAMP: list[str] = []


#: The subpackages of the physics core: every module there enters the kernels' digest
#: (compiled functions, and the constants and helpers they freeze in when compiled).
CORE_SUBPACKAGES = ("sph", "mechanics")
#: A module elsewhere enters the digest when it compiles a function itself.
_COMPILES = re.compile(rb"(?m)^\s*@(nb|numba)\.(njit|jit|vectorize|guvectorize|stencil)\b"
                       rb"|(nb|numba)\.(njit|jit)\(")


def numba_sources_digest(root: Path) -> str:
    """SHA-256 over the modules under ``root`` that the compiled kernels are built from
    (their relative paths and contents): every module of :data:`CORE_SUBPACKAGES` and any
    other that compiles a function. Edits elsewhere (the command line, the studies, the
    FMI layer) leave the compiled kernels valid."""
    digest = hashlib.sha256()
    for path in sorted(Path(root).rglob("*.py")):
        if "__pycache__" in path.parts:
            continue
        rel = path.relative_to(root)
        data = path.read_bytes()
        if rel.parts[0] in CORE_SUBPACKAGES or _COMPILES.search(data):
            digest.update(rel.as_posix().encode() + b"\0" + data + b"\0")
    return digest.hexdigest()


def package_stamp() -> str:
    """:func:`numba_sources_digest` of this package, computed once per process: the
    freshness stamp of every cached kernel of the package."""
    if not _PACKAGE_STAMP:
        _PACKAGE_STAMP.append(numba_sources_digest(PACKAGE_DIR))
    return _PACKAGE_STAMP[0]


def package_cache_dir() -> Path:
    """The per-user folder of this package's compiled kernels:
    ``cache_root() / slosh_fmu_<first 12 hex digits of package_stamp()>``."""
    return cache_root() / f"{PACKAGE_CACHE_PREFIX}{package_stamp()[:12]}"


def prune_cache(root: Path, keep: str, max_age_days: float = MAX_AGE_DAYS) -> list[str]:
    """Remove the folders ``slosh_fmu_*`` under ``root`` other than ``keep`` in which no
    file was written for ``max_age_days`` (compilations of sources that have changed
    since); returns their names. Errors (a folder in use, no permission) are ignored."""
    limit = time.time() - max_age_days * 86400.0
    removed = []
    for folder in sorted(Path(root).glob(PACKAGE_CACHE_PREFIX + "*")):
        if folder.name == keep or not folder.is_dir():
            continue
        try:
            newest = max((f.stat().st_mtime for f in folder.rglob("*") if f.is_file()),
                         default=folder.stat().st_mtime)
            if newest < limit:
                shutil.rmtree(folder)
                removed.append(folder.name)
        except OSError:
            continue
    return removed


def _ensure_folder(top: Path, sub: Path | None = None) -> Path:
    """Make the cache folder ``top`` (a child of :func:`cache_root`; its stale siblings
    are pruned when it is new) and ``top / sub``; returns the latter. OSError if a
    folder cannot be made."""
    if not top.is_dir():
        top.mkdir(parents=True, exist_ok=True)
        prune_cache(top.parent, keep=top.name)
    path = top / sub if sub is not None else top
    path.mkdir(parents=True, exist_ok=True)
    return path


class PackageCacheLocator(_nb_caching._CacheLocator):
    """numba cache locator for the kernels of this package's own files (not a bundle):
    :func:`package_cache_dir` (a per-user folder named after :func:`numba_sources_digest`,
    which is also the freshness stamp), one subfolder per package subfolder. An edit of
    any module the kernels are built from recompiles every cached kernel, and two
    checkouts or installs of the same sources share one compilation. When the per-user
    folder cannot be written, the ``__pycache__`` folder beside the source file (as
    numba's in-tree locator); files of other packages, or neither folder writable, are
    left to numba's stock locators."""

    _slosh_fmu_locator = True

    def __init__(self, py_func, py_file, cache_path):
        self._py_file = py_file
        self._lineno = py_func.__code__.co_firstlineno
        self._cache_path = str(cache_path)

    def get_cache_path(self):
        return self._cache_path

    def get_source_stamp(self):
        return package_stamp()

    def get_disambiguator(self):
        return str(self._lineno)

    @classmethod
    def from_function(cls, py_func, py_file):
        path = Path(py_file).resolve()
        if PACKAGE_DIR not in path.parents or not path.is_file():
            return None
        folders = [path.parent / "__pycache__"]
        try:
            sub = path.parent.relative_to(PACKAGE_DIR)
            folders.insert(0, _ensure_folder(package_cache_dir(), sub))
        except OSError:
            pass
        for folder in folders:
            self = cls(py_func, py_file, folder)
            try:
                self.ensure_cache_path()     # numba's own check that it can write there
            except OSError:
                continue
            return self
        return None


def _cache_impl_class():
    """numba's CacheImpl (its name lost the underscore in numba 0.59)."""
    impl = getattr(_nb_caching, "CacheImpl", None) or getattr(_nb_caching, "_CacheImpl", None)
    if impl is None or not hasattr(impl, "_locator_classes"):  # pragma: no cover
        raise ImportError("numba.core.caching has no CacheImpl._locator_classes; "
                          f"numba {getattr(_nb_caching, 'numba', None)} is not supported")
    return impl


def install_cache_locator() -> bool:
    """Put :class:`ContentCacheLocator` and :class:`PackageCacheLocator` first in numba's
    locator list (idempotent: once per process, whichever copy of the package asks).

    Must run before the package's kernel modules are imported: numba picks a function's
    locator when the ``@njit(cache=True)`` decorator runs. Returns True if it was
    installed now, False if it already was (or ``$SLOSH_FMU_STOCK_NUMBA_CACHE`` is set,
    for comparisons with numba's own cache).
    """
    classes = _cache_impl_class()._locator_classes
    if any(getattr(c, "_slosh_fmu_locator", False) for c in classes):
        return False
    if os.environ.get(STOCK_CACHE_ENV):
        return False    # benchmarks: numba's stock, path-keyed cache
    classes[0:0] = [ContentCacheLocator, PackageCacheLocator]
    pkg = __name__.partition(".")[0]
    if pkg.startswith(BUNDLE_PREFIX):
        late = [m for m in KERNEL_MODULES if f"{pkg}.{m}" in sys.modules]
        if late:
            warnings.warn(f"{pkg}: kernel modules {late} were imported before the cache "
                          "locator; their kernels use numba's stock cache")
    return True
