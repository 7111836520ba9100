"""build_fmu.py: the two FMUs' packaging, modelDescription.xml, bundle and numba cache
locator, and the SSP system of paper case C."""

import hashlib
import math
import os
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from numba.core import caching

from slosh_fmu.fmi.bundle import bundle_name
from slosh_fmu.fmi.model_description import postprocess_model_description
from slosh_fmu.fmi.ssp import PAPER_C_STEP, PAPER_C_STOP, SSD_NS
from slosh_fmu.fmi.variables import SLOSH_TANK_VARIABLES
from slosh_fmu.numba_cache import (
    BUNDLE_NAME_FILE,
    BUNDLE_PREFIX,
    CACHE_DIR_ENV,
    ContentCacheLocator,
    PackageCacheLocator,
    _cache_impl_class,
    install_cache_locator,
    numba_sources_digest,
    package_stamp,
    prune_cache,
)

ROOT = Path(__file__).resolve().parents[1]
NS = {p: SSD_NS[p] for p in ("ssd", "ssc", "ssv", "osp")}
FMUS = ("SloshTank", "RigidTank")


@pytest.fixture(scope="module")
def dist(tmp_path_factory):
    out = tmp_path_factory.mktemp("dist")
    subprocess.run([sys.executable, str(ROOT / "build_fmu.py"), "--out", str(out)], check=True,
                   capture_output=True)
    return out


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validation_reports_no_problems(dist, name):
    assert validate_fmu(str(dist / f"{name}.fmu")) == []


@pytest.mark.parametrize("name", FMUS)
def test_capabilities(dist, name):
    cs = read_model_description(str(dist / f"{name}.fmu")).coSimulation
    assert cs.modelIdentifier == name
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert cs.canHandleVariableCommunicationStepSize


def _variables(dist, name):
    md = read_model_description(str(dist / f"{name}.fmu"))
    return md, {v.name: v for v in md.modelVariables}


def test_slosh_outputs_depend_on_no_input(dist):
    """The slosh load depends on the liquid's state only (docs/fmu.md, Model structure): every output says so,
    and no initial value depends on the accelerations (no algebraic loop at init)."""
    md, var = _variables(dist, "SloshTank")
    assert [u.variable.name for u in md.outputs] == [
        s.name for s in SLOSH_TANK_VARIABLES if s.causality == "output"]
    assert all(u.dependencies == [] for u in md.outputs)
    accelerations = {var[n] for n in ("ax", "ay", "alpha")}
    for u in md.initialUnknowns:
        assert not accelerations & set(u.dependencies)
    fx = next(u for u in md.initialUnknowns if u.variable.name == "slosh_Fx")
    assert var["phi"] in fx.dependencies and var["dx"] in fx.dependencies


def test_rigid_accelerations_depend_on_the_loads_and_positions_do_not(dist):
    md, var = _variables(dist, "RigidTank")
    loads = {var[n] for n in ("slosh_Fx", "slosh_Fy", "slosh_Mz", "ext_Fx", "ext_Fy", "ext_Mz")}
    deps = {u.variable.name: set(u.dependencies) for u in md.outputs}
    for n in ("ax", "ay", "alpha", "reaction_Fx", "reaction_Fy", "reaction_Mz"):
        assert deps[n] == loads
    for n in ("x", "y", "phi", "vx", "vy", "omega"):
        assert deps[n] == set()


def test_units_descriptions_and_start_values(dist):
    _, slosh = _variables(dist, "SloshTank")
    _, rigid = _variables(dist, "RigidTank")
    assert (slosh["slosh_Fx"].unit, slosh["slosh_Mz"].unit, slosh["omega"].unit) == ("N", "N.m", "rad/s")
    assert (rigid["mass"].unit, rigid["inertia"].unit, rigid["push_omega"].unit) == ("kg", "kg.m2", "rad/s")
    assert slosh["tank_length"].start == "0.96" and slosh["kernel"].start == "wendland-c2"
    assert rigid["joint"].start == "prismatic-x"
    assert all(v.description for v in slosh.values()) and all(v.description for v in rigid.values())
    assert slosh["particle_count"].type == "Integer" and slosh["particle_count"].variability == "discrete"


def test_fmu_carries_the_bundle_it_names(dist):
    with zipfile.ZipFile(dist / "SloshTank.fmu") as z:
        names = z.namelist()
        bundle = z.read(f"resources/{BUNDLE_NAME_FILE}").decode().strip()
        solver = z.read(f"resources/{bundle}/sph/solver.py")
    assert bundle == bundle_name()
    assert solver == (ROOT / "slosh_fmu" / "sph" / "solver.py").read_bytes()
    assert "resources/slosh_tank.py" in names and "binaries/linux64/SloshTank.so" in names
    assert not any("__pycache__" in n or n.endswith((".pyc", ".nbi", ".nbc")) for n in names)


def test_bundle_name_follows_every_source(tmp_path):
    pkg = tmp_path / "slosh_fmu"
    shutil.copytree(ROOT / "slosh_fmu", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    name = bundle_name(pkg)
    assert name == bundle_name(ROOT / "slosh_fmu")       # content, not path
    assert name.startswith(BUNDLE_PREFIX + "0_")
    with open(pkg / "sph" / "eos.py", "a") as f:
        f.write("\n# a change in one kernel module\n")
    assert bundle_name(pkg) != name


def test_postprocess_refuses_a_table_that_does_not_match(dist):
    with zipfile.ZipFile(dist / "RigidTank.fmu") as z:
        xml = z.read("modelDescription.xml")
    with pytest.raises(RuntimeError, match="differ from the table"):
        postprocess_model_description(xml, SLOSH_TANK_VARIABLES)


# --------------------------------------------------------------------------------------
# the content-keyed numba cache locator
# --------------------------------------------------------------------------------------
def _function_in(path: Path):
    src = "def kernel(a):\n    return a + 1\n"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(src)
    ns = {}
    exec(compile(src, str(path), "exec"), ns)
    return ns["kernel"]


def test_locator_keys_bundled_files_by_content(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
    bundle = BUNDLE_PREFIX + "0_1_0_0123456789ab"
    first = tmp_path / "unzip1" / "resources" / bundle / "kernels.py"
    second = tmp_path / "unzip2" / "resources" / bundle / "kernels.py"
    loc1 = ContentCacheLocator.from_function(_function_in(first), str(first))
    loc2 = ContentCacheLocator.from_function(_function_in(second), str(second))
    assert loc1.get_cache_path() == loc2.get_cache_path() == str(tmp_path / "cache" / bundle)
    assert loc1.get_source_stamp() == loc2.get_source_stamp() == hashlib.sha256(
        first.read_bytes()).hexdigest()
    assert loc1.get_disambiguator() == "1"
    assert Path(loc1.get_cache_path()).is_dir()


def test_locator_leaves_other_files_to_numba(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
    plain = tmp_path / "slosh_fmu" / "kernels.py"
    assert ContentCacheLocator.from_function(_function_in(plain), str(plain)) is None


def test_locator_is_installed_once_and_first():
    install_cache_locator()
    assert install_cache_locator() is False
    classes = _cache_impl_class()._locator_classes
    # this package's pair or an FMU's copy of it, first, once
    assert [c.__name__ for c in classes[:2]] == ["ContentCacheLocator", "PackageCacheLocator"]
    assert sum(getattr(c, "_slosh_fmu_locator", False) for c in classes) == 2
    assert classes is caching.CacheImpl._locator_classes


def test_package_digest_covers_the_modules_the_kernels_are_built_from(tmp_path):
    """An edit of any module the kernels are built from (a callee the pair loop inlines,
    a module outside the physics core that compiles a function) changes the stamp of
    every cached kernel of the package, so none is loaded stale; other edits do not."""
    pkg = tmp_path / "slosh_fmu"
    shutil.copytree(ROOT / "slosh_fmu", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = numba_sources_digest(pkg)
    assert before == numba_sources_digest(ROOT / "slosh_fmu")        # content, not path
    with open(pkg / "sph" / "kernels.py", "a") as f:
        f.write("\n# an edit of a kernel the pair loop inlines\n")
    assert numba_sources_digest(pkg) != before
    with open(pkg / "scene" / "model.py", "a") as f:                # no numba code there
        f.write("\n# an edit of the scene's dataclasses\n")
    with open(pkg / "studies" / "tradeoff.py", "a") as f:           # imports numba, compiles nothing
        f.write("\n# an edit of a study\n")
    (pkg / "sph" / "kernels.py").write_bytes((ROOT / "slosh_fmu" / "sph" / "kernels.py").read_bytes())
    assert numba_sources_digest(pkg) == before
    with open(pkg / "scene" / "model.py", "a") as f:
        f.write("\n@nb.njit(cache=True)\ndef _compiled():\n    return 1\n")
    assert numba_sources_digest(pkg) != before


def test_package_locator_takes_the_package_files_only(tmp_path, monkeypatch):
    """The package's kernels go to a per-user folder named after the digest of its numba
    sources (shared by every checkout of the same sources), one subfolder per package
    subfolder; the in-tree ``__pycache__`` when that folder cannot be written."""
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "cache"))
    kernel = ROOT / "slosh_fmu" / "sph" / "kernels.py"
    loc = PackageCacheLocator.from_function(_function_in(tmp_path / "k.py"), str(kernel))
    assert loc.get_source_stamp() == package_stamp()
    assert loc.get_cache_path() == str(tmp_path / "cache" / f"slosh_fmu_{package_stamp()[:12]}"
                                       / "sph")
    assert Path(loc.get_cache_path()).is_dir()
    (tmp_path / "file").write_text("not a folder")
    monkeypatch.setenv(CACHE_DIR_ENV, str(tmp_path / "file" / "cache"))
    loc = PackageCacheLocator.from_function(_function_in(tmp_path / "k.py"), str(kernel))
    assert loc.get_cache_path() == str(kernel.parent / "__pycache__")
    other = tmp_path / "elsewhere" / "kernels.py"
    assert PackageCacheLocator.from_function(_function_in(other), str(other)) is None


def test_prune_cache_removes_stale_folders_only(tmp_path):
    """Folders of compilations not written to for longer than the age limit go; recent
    ones, the one in use and folders that are not the package's stay."""
    now = time.time()
    for name, age_days in (("slosh_fmu_old", 40), ("slosh_fmu_bundled_old", 31),
                           ("slosh_fmu_recent", 2), ("slosh_fmu_in_use", 90), ("other", 90)):
        f = tmp_path / name / "sph" / "k.nbi"
        f.parent.mkdir(parents=True)
        f.write_text("x")
        os.utime(f, (now - age_days * 86400, now - age_days * 86400))
    removed = prune_cache(tmp_path, keep="slosh_fmu_in_use", max_age_days=30)
    assert sorted(removed) == ["slosh_fmu_bundled_old", "slosh_fmu_old"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["other", "slosh_fmu_in_use",
                                                           "slosh_fmu_recent"]


# --------------------------------------------------------------------------------------
# the SSP system structure of paper case C
# --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def ssd(dist):
    path = dist / "paper-c.ssd"
    return path, ET.parse(path).getroot()


def test_ssd_is_ssp_1_0_with_literal_prefixes(ssd):
    path, root = ssd
    assert root.tag == f"{{{NS['ssd']}}}SystemStructureDescription"
    assert root.get("version") == "1.0" and root.get("name") == "paper-c"
    text = path.read_text()
    # libcosim's parser matches the prefixes literally (boost property_tree)
    assert "<ssd:SystemStructureDescription" in text and "<ssv:ParameterSet" in text


def test_ssd_components_and_connectors_match_the_fmus(ssd, dist):
    path, root = ssd
    comps = root.findall("ssd:System/ssd:Elements/ssd:Component", NS)
    assert {c.get("name"): c.get("source") for c in comps} == {
        "slosh": "SloshTank.fmu", "tank": "RigidTank.fmu"}
    for comp in comps:
        md = read_model_description(str(path.parent / comp.get("source")))
        expected = {v.name: (v.causality, v.type) for v in md.modelVariables
                    if v.causality in ("input", "output")}
        found = {}
        for c in comp.findall("ssd:Connectors/ssd:Connector", NS):
            (kind_node,) = list(c)
            found[c.get("name")] = (c.get("kind"), kind_node.tag.split("}")[1])
        assert found == expected


def test_ssd_connects_same_named_outputs_to_inputs(ssd):
    _, root = ssd
    links = [(c.get("startElement"), c.get("startConnector"), c.get("endElement"),
              c.get("endConnector")) for c in root.findall("ssd:System/ssd:Connections/ssd:Connection", NS)]
    kin = ["x", "y", "phi", "vx", "vy", "omega", "ax", "ay", "alpha"]
    assert sorted(links) == sorted([("tank", n, "slosh", n) for n in kin] +
                                   [("slosh", n, "tank", n) for n in ("slosh_Fx", "slosh_Fy", "slosh_Mz")] +
                                   [("slosh", n, "tank", n) for n in ("wall_stiffness_x", "wall_stiffness_y",
                                                                      "wall_stiffness_phi")])


def test_ssd_binds_the_case_parameters(ssd, dist):
    _, root = ssd
    values = {}
    for comp in root.findall("ssd:System/ssd:Elements/ssd:Component", NS):
        md = read_model_description(str(dist / comp.get("source")))
        params = {v.name for v in md.modelVariables if v.causality == "parameter"}
        pset = comp.find("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet", NS)
        assert pset.get("version") == "1.0"
        for p in pset.findall("ssv:Parameters/ssv:Parameter", NS):
            assert p.get("name") in params
            (value,) = list(p)
            values[comp.get("name"), p.get("name")] = value.get("value")
    assert float(values["tank", "mass"]) == 100.0 and float(values["tank", "push_amplitude"]) == 30.0
    assert float(values["tank", "push_omega"]) == math.pi
    assert values["tank", "joint"] == "prismatic-x"
    assert (float(values["slosh", "tank_length"]), float(values["slosh", "fill_depth"])) == (0.96, 0.192)
    exp = root.find("ssd:DefaultExperiment", NS)
    step = exp.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    assert float(step.get("baseStepSize")) == PAPER_C_STEP
    assert float(exp.get("stopTime")) == PAPER_C_STOP


def test_an_installed_wheel_ships_the_scenes_and_builds_the_fmus(tmp_path):
    """A user who installs the wheel (not the checkout) gets the shipped scenes and can
    build both FMUs: the slave scripts travel inside the package (pyproject.toml maps
    ``models/`` to ``slosh_fmu.fmi.model_sources``). The wheel is unpacked into a folder of
    its own and run from a working directory outside the checkout, so nothing of the
    checkout is on the path."""
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps",
                    "-w", str(wheels), str(ROOT)], check=True, capture_output=True)
    site = tmp_path / "site"
    (wheel,) = wheels.glob("slosh_fmu-*.whl")
    with zipfile.ZipFile(wheel) as z:
        z.extractall(site)
    work = tmp_path / "work"
    work.mkdir()
    code = ("import slosh_fmu, slosh_fmu.fmi.build as b; from pathlib import Path; "
            "assert Path(slosh_fmu.__file__).is_relative_to(Path.cwd().parent / 'site'), "
            "slosh_fmu.__file__; print(len(slosh_fmu.available_scenes())); "
            "[print(b.build_fmu(n, Path('dist')).name) for n in ('SloshTank', 'RigidTank')]")
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    run = subprocess.run([sys.executable, "-c", code], cwd=work, env=env, capture_output=True,
                         text=True)
    assert run.returncode == 0, run.stderr[-2000:]
    lines = run.stdout.split()
    shipped = sorted(p.stem for p in (ROOT / "slosh_fmu" / "scene" / "scenes").glob("*.toml"))
    assert int(lines[0]) == len(shipped)
    assert lines[1:] == ["SloshTank.fmu", "RigidTank.fmu"]
    for name in ("SloshTank", "RigidTank"):
        assert validate_fmu(str(work / "dist" / f"{name}.fmu")) == []
