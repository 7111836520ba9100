"""Build the slosh and rigid-tank FMUs and the SSP system of paper case C (issue 4).

    python build_fmu.py [--out dist] [--only SloshTank] [--no-ssd]

writes ``SloshTank.fmu``, ``RigidTank.fmu`` (FMI 2.0 co-simulation, pythonfmu 0.7.0) and
``paper-c.ssd`` (SSP 1.0: the two FMUs, same-named variables connected, the parameters of
paper case C with F0 = 30 N and m = 100 kg) into the folder ``--out`` (default ``dist``).

Each FMU carries in its resources folder a copy of the ``slosh_fmu`` package under the name
``slosh_fmu_bundled_<version>_<hash of its sources>`` (:func:`bundle_name`), which no
installed copy can shadow and which keys the per-user numba cache
(``slosh_fmu.fmu_support.ContentCacheLocator``). pythonfmu writes no units, descriptions of
the model structure or dependencies: :func:`postprocess_model_description` adds units,
start values it lacks, and a complete ``ModelStructure`` (outputs with their same-instant
input dependencies, initial unknowns) from the variable tables of ``slosh_fmu.fmu_support``.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

HERE = Path(__file__).resolve().parent
PACKAGE = HERE / "slosh_fmu"
MODELS = HERE / "models"

#: FMU name -> slave script.
SCRIPTS = {"SloshTank": MODELS / "slosh_tank.py", "RigidTank": MODELS / "rigid_tank.py"}
#: The scripts' shared bootstrap (finding the bundle, the FMI boundary), shipped beside them.
SLAVE_COMMON = MODELS / "fmu_slave.py"
#: CoSimulation capabilities (pythonfmu's FMI2_MODEL_OPTIONS names).
FMU_OPTIONS = dict(canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                   canHandleVariableCommunicationStepSize=True, needsExecutionTool=True)
#: Files of the package that travel in the bundle.
BUNDLE_SUFFIXES = (".py", ".toml")


def _specs(name: str):
    from slosh_fmu import fmu_support
    return {"SloshTank": fmu_support.SLOSH_TANK_VARIABLES,
            "RigidTank": fmu_support.RIGID_TANK_VARIABLES}[name]


# --------------------------------------------------------------------------------------
# Bundling
# --------------------------------------------------------------------------------------
def bundle_files(pkg_dir: Path = PACKAGE) -> list[Path]:
    """The package's files that go into the bundle (sources and scenes), sorted."""
    return sorted(p for p in pkg_dir.rglob("*") if p.is_file() and p.suffix in BUNDLE_SUFFIXES
                  and "__pycache__" not in p.parts)


def bundle_name(pkg_dir: Path = PACKAGE) -> str:
    """``slosh_fmu_bundled_<version>_<12 hex digits of the SHA-256 of every bundled file's
    relative path and content>``: a new name whenever any source changes."""
    from slosh_fmu import __version__
    from slosh_fmu.fmu_support import BUNDLE_PREFIX
    h = hashlib.sha256()
    for p in bundle_files(pkg_dir):
        h.update(p.relative_to(pkg_dir).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return f"{BUNDLE_PREFIX}{__version__.replace('.', '_')}_{h.hexdigest()[:12]}"


def write_bundle(staging: Path, pkg_dir: Path = PACKAGE) -> tuple[str, list[Path]]:
    """Copy the package into ``staging/<bundle name>/`` and write the name file; returns
    the name and the project files to hand to pythonfmu's builder."""
    from slosh_fmu.fmu_support import BUNDLE_NAME_FILE
    name = bundle_name(pkg_dir)
    dest = staging / name
    for p in bundle_files(pkg_dir):
        target = dest / p.relative_to(pkg_dir)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(p, target)
    (staging / BUNDLE_NAME_FILE).write_text(name + "\n")
    return name, [dest, staging / BUNDLE_NAME_FILE]


# --------------------------------------------------------------------------------------
# modelDescription.xml
# --------------------------------------------------------------------------------------
def postprocess_model_description(xml: bytes, specs) -> bytes:
    """Complete pythonfmu's modelDescription.xml from the variable table ``specs``.

    Adds UnitDefinitions and the unit of each Real, checks that the variables are exactly
    the table's (same order), and replaces ModelStructure: every output with
    ``dependencies`` = the indices of the inputs it depends on at the same instant (empty:
    none; pythonfmu's missing attribute would mean "all inputs"), and InitialUnknowns with
    the parameters and the inputs its initial value depends on.
    """
    from slosh_fmu.fmu_support import UNITS

    root = ET.fromstring(xml)
    variables = root.find("ModelVariables").findall("ScalarVariable")
    names = [v.get("name") for v in variables]
    if names != [s.name for s in specs]:
        raise RuntimeError(f"modelDescription variables {names} differ from the table "
                           f"{[s.name for s in specs]}")
    index = {s.name: i + 1 for i, s in enumerate(specs)}
    for var, spec in zip(variables, specs):
        var.set("description", spec.description)
        if spec.unit is not None:
            var.find(spec.type).set("unit", spec.unit)
    _insert_units(root, sorted({s.unit for s in specs if s.unit}), UNITS)
    old = root.find("ModelStructure")
    if old is not None:
        root.remove(old)
    structure = ET.SubElement(root, "ModelStructure")
    params = [index[s.name] for s in specs if s.causality == "parameter"]
    outputs = [s for s in specs if s.causality == "output"]
    out_node = ET.SubElement(structure, "Outputs")
    for s in outputs:
        deps = sorted(index[d] for d in s.depends)
        ET.SubElement(out_node, "Unknown", index=str(index[s.name]),
                      dependencies=" ".join(map(str, deps)))
    init_node = ET.SubElement(structure, "InitialUnknowns")
    for s in outputs:
        deps = sorted(params + [index[d] for d in s.init_depends])
        ET.SubElement(init_node, "Unknown", index=str(index[s.name]),
                      dependencies=" ".join(map(str, deps)))
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def _insert_units(root: ET.Element, used: list[str], units: dict) -> None:
    """UnitDefinitions go right after CoSimulation (FMI 2.0 element order)."""
    node = ET.Element("UnitDefinitions")
    for name in used:
        unit = ET.SubElement(node, "Unit", name=name)
        ET.SubElement(unit, "BaseUnit", {k: str(v) for k, v in units[name].items()})
    children = list(root)
    at = children.index(root.find("CoSimulation")) + 1
    root.insert(at, node)


def rewrite_member(archive: Path, member: str, data: bytes) -> None:
    """Replace one file of a zip archive (rewrites the archive)."""
    tmp = archive.with_suffix(".tmp")
    with zipfile.ZipFile(archive) as src, zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            dst.writestr(item, data if item.filename == member else src.read(item.filename))
    tmp.replace(archive)


# --------------------------------------------------------------------------------------
# Building
# --------------------------------------------------------------------------------------
def build_fmu(name: str, out: Path) -> Path:
    """Build ``<out>/<name>.fmu`` from its slave script and the bundle; post-process it."""
    from pythonfmu.builder import FmuBuilder

    out.mkdir(parents=True, exist_ok=True)
    before = set(sys.modules)
    with tempfile.TemporaryDirectory(prefix="slosh_fmu_build_") as tmp:
        _, project_files = write_bundle(Path(tmp))
        fmu = Path(FmuBuilder.build_FMU(SCRIPTS[name], dest=out,
                                        project_files=project_files + [SLAVE_COMMON],
                                        **FMU_OPTIONS))
    # pythonfmu imported the script and the bundle from the deleted build folder: forget
    # them, so that an FMU loaded later in this process imports its own copies.
    for mod in set(sys.modules) - before:
        if mod.startswith("slosh_fmu_bundled_") or mod in (SCRIPTS[name].stem, SLAVE_COMMON.stem):
            del sys.modules[mod]
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml")
    rewrite_member(fmu, "modelDescription.xml", postprocess_model_description(xml, _specs(name)))
    return fmu


# --------------------------------------------------------------------------------------
# SSP system structure of paper case C
# --------------------------------------------------------------------------------------
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
          "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}

def paper_c_parameters() -> dict:
    """Paper case C, F0 = 30 N, m = 100 kg (SPEC §7, scene ``paper-c-30N-100kg``): the two
    FMUs' parameters, from the scene through the same mapping the fmpy masters use, so
    the SSP system and the masters run the same physics."""
    from slosh_fmu.coupling import fmu_parameters
    from slosh_fmu.scene import load_scene
    slosh, rigid = fmu_parameters(load_scene("paper-c-30N-100kg"))
    return {"SloshTank": slosh, "RigidTank": rigid}


PAPER_C_COMPONENTS = {"SloshTank": "slosh", "RigidTank": "tank"}
PAPER_C_STEP = 0.005      # s, communication step of the fixed-step master
PAPER_C_STOP = 10.0       # s


def _q(prefix: str, tag: str) -> str:
    return f"{{{SSD_NS[prefix]}}}{tag}"


def connections(specs_a, specs_b):
    """(output of a, input of b) pairs with the same name."""
    outs = {s.name for s in specs_a if s.causality == "output"}
    return [s.name for s in specs_b if s.causality == "input" and s.name in outs]


def write_ssd(path: Path, fmu_dir: Path) -> Path:
    """Write the SSP 1.0 SystemStructureDescription of paper case C (30 N, 100 kg).

    Components reference the FMUs relative to the .ssd's folder; every output of one FMU
    is connected to the same-named input of the other; the case's parameters are bound as
    an inline ParameterSet; the DefaultExperiment carries an OSP fixed-step annotation
    (libcosim's ``CosimExecution.from_ssp_file`` reads it).
    """
    for prefix, uri in SSD_NS.items():
        ET.register_namespace(prefix, uri)
    root = ET.Element(_q("ssd", "SystemStructureDescription"),
                      {"version": "1.0", "name": "paper-c",
                       "generationTool": "slosh-fmu build_fmu.py",
                       "description": "Paper case C: tank B pushed by 30 N sin(pi t), "
                                      "empty tank 100 kg, translation along x"})
    system = ET.SubElement(root, _q("ssd", "System"),
                           {"name": "paper-c", "description": "slosh FMU coupled to the rigid tank"})
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    case = paper_c_parameters()
    for fmu, comp in PAPER_C_COMPONENTS.items():
        source = Path(fmu_dir, f"{fmu}.fmu").resolve()
        rel = Path(shutil.os.path.relpath(source, path.parent.resolve())).as_posix()
        node = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": comp, "source": rel, "type": "application/x-fmu-sharedlibrary",
                              "implementation": "CoSimulation"})
        _connectors(node, _specs(fmu))
        _parameters(node, _specs(fmu), case[fmu])
    links = ET.SubElement(system, _q("ssd", "Connections"))
    pairs = [("SloshTank", "RigidTank"), ("RigidTank", "SloshTank")]
    for a, b in pairs:
        for var in connections(_specs(a), _specs(b)):
            ET.SubElement(links, _q("ssd", "Connection"),
                          {"startElement": PAPER_C_COMPONENTS[a], "startConnector": var,
                           "endElement": PAPER_C_COMPONENTS[b], "endConnector": var})
    exp = ET.SubElement(root, _q("ssd", "DefaultExperiment"),
                        {"startTime": "0.0", "stopTime": repr(PAPER_C_STOP)})
    ann = ET.SubElement(ET.SubElement(exp, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                        {"type": "com.opensimulationplatform"})
    ET.SubElement(ET.SubElement(ann, _q("osp", "Algorithm")), _q("osp", "FixedStepAlgorithm"),
                  {"baseStepSize": repr(PAPER_C_STEP)})
    ET.indent(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)
    return path


def _connectors(node: ET.Element, specs) -> None:
    conns = ET.SubElement(node, _q("ssd", "Connectors"))
    for s in specs:
        if s.causality in ("input", "output"):
            c = ET.SubElement(conns, _q("ssd", "Connector"), {"name": s.name, "kind": s.causality})
            ET.SubElement(c, _q("ssc", s.type))


def _parameters(node: ET.Element, specs, values: dict) -> None:
    types = {s.name: s.type for s in specs if s.causality == "parameter"}
    unknown = sorted(set(values) - set(types))
    if unknown:
        raise KeyError(f"case parameters {unknown} are not parameters of the FMU")
    binding = ET.SubElement(ET.SubElement(node, _q("ssd", "ParameterBindings")),
                            _q("ssd", "ParameterBinding"))
    pset = ET.SubElement(ET.SubElement(binding, _q("ssd", "ParameterValues")),
                         _q("ssv", "ParameterSet"), {"version": "1.0", "name": "paper-c"})
    params = ET.SubElement(pset, _q("ssv", "Parameters"))
    for name, value in values.items():
        p = ET.SubElement(params, _q("ssv", "Parameter"), {"name": name})
        text = value if types[name] == "String" else repr(value)
        ET.SubElement(p, _q("ssv", types[name]), {"value": str(text)})


# --------------------------------------------------------------------------------------
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="dist", help="output folder (default: dist)")
    parser.add_argument("--only", choices=sorted(SCRIPTS), action="append",
                        help="build only this FMU (repeatable)")
    parser.add_argument("--no-ssd", action="store_true", help="do not write paper-c.ssd")
    args = parser.parse_args(argv)
    out = Path(args.out)
    for name in args.only or sorted(SCRIPTS):
        print(build_fmu(name, out))
    if not args.no_ssd:
        print(write_ssd(out / "paper-c.ssd", out))
    return 0


if __name__ == "__main__":
    if str(HERE) not in sys.path:
        sys.path.insert(0, str(HERE))
    sys.exit(main())
