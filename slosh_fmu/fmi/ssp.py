"""SSP 1.0 system structures that libcosim reads: two FMUs, same-named variables connected,
their parameters bound, a fixed-step experiment.

- :func:`write_ssd`: paper case C, SloshTank.fmu on RigidTank.fmu (``paper-c.ssd``);
- :func:`write_tld_ssd`: a tuned liquid damper, SloshTank.fmu on the Structure FMU written
  in C (``tld.ssd``, :mod:`slosh_fmu.fmi.tld`);
- :func:`write_system_ssd`: the general writer both use.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from ..scene.loader import load_scene
from ..theory.tld import TLDSystem, tank_b_damper
from .parameters import fmu_parameters
from .tld import tld_parameters
from .variables import RIGID_TANK_VARIABLES, SLOSH_TANK_VARIABLES, VarSpec

VARIABLES = {"SloshTank": SLOSH_TANK_VARIABLES, "RigidTank": RIGID_TANK_VARIABLES}

#: XML namespaces of an SSP 1.0 .ssd with OSP annotations.
SSD_NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
          "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
          "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}

def paper_c_parameters() -> dict:
    """Paper case C, F0 = 30 N, m = 100 kg (scene ``paper-c-30N-100kg``): the two
    FMUs' parameters, from the scene through the same mapping the fmpy masters use, so
    the SSP system and the masters run the same physics."""
    slosh, rigid = fmu_parameters(load_scene("paper-c-30N-100kg"))
    return {"SloshTank": slosh, "RigidTank": rigid}


PAPER_C_COMPONENTS = {"SloshTank": "slosh", "RigidTank": "tank"}
PAPER_C_STEP = 0.005      # s, communication step of the fixed-step master
PAPER_C_STOP = 10.0       # s

#: The tuned liquid damper's components (FMU -> instance name) and experiment.
TLD_COMPONENTS = {"SloshTank": "slosh", "Structure": "structure"}
TLD_STEP = 0.01           # s
TLD_STOP = 60.0           # s
TLD_FORCE = 2.0           # N, amplitude of the structure's built-in force (small amplitude)
TLD_DX = 0.032            # m, SPH spacing bound in tld.ssd (coarse: 30 x 6 particles)


def _q(prefix: str, tag: str) -> str:
    return f"{{{SSD_NS[prefix]}}}{tag}"


def connections(specs_a, specs_b):
    """(output of a, input of b) pairs with the same name."""
    outs = {s.name for s in specs_a if s.causality == "output"}
    return [s.name for s in specs_b if s.causality == "input" and s.name in outs]


def fmu_variables(fmu: Path) -> tuple[VarSpec, ...]:
    """The variables of any FMI 2.0 FMU as :class:`VarSpec` (name, causality, type; start,
    unit and description left empty), read from its modelDescription.xml."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    types = ("Real", "Integer", "Boolean", "String", "Enumeration")
    return tuple(VarSpec(v.get("name"), v.get("causality", "local"),
                         next(c.tag for c in v if c.tag in types), None, None, "")
                 for v in root.iter("ScalarVariable"))


def write_system_ssd(path: Path, fmu_dir: Path, *, name: str, description: str,
                     components: dict, step: float, stop: float,
                     system_description: str | None = None) -> Path:
    """Write an SSP 1.0 SystemStructureDescription of FMUs in ``fmu_dir``.

    ``components``: FMU name -> (instance name, variables, parameter values); a
    component references ``<fmu_dir>/<FMU name>.fmu`` relative to the .ssd's folder; every
    output of one FMU is connected to the same-named input of another; the parameters are
    bound as an inline ParameterSet; the DefaultExperiment carries an OSP fixed-step
    annotation of ``step`` s (libcosim's ``CosimExecution.from_ssp_file`` reads it).
    """
    for prefix, uri in SSD_NS.items():
        ET.register_namespace(prefix, uri)
    root = ET.Element(_q("ssd", "SystemStructureDescription"),
                      {"version": "1.0", "name": name,
                       "generationTool": "slosh-fmu build_fmu.py", "description": description})
    system = ET.SubElement(root, _q("ssd", "System"),
                           {"name": name, "description": system_description or description})
    elements = ET.SubElement(system, _q("ssd", "Elements"))
    for fmu, (comp, specs, values) in components.items():
        source = Path(fmu_dir, f"{fmu}.fmu").resolve()
        rel = Path(os.path.relpath(source, path.parent.resolve())).as_posix()
        node = ET.SubElement(elements, _q("ssd", "Component"),
                             {"name": comp, "source": rel, "type": "application/x-fmu-sharedlibrary",
                              "implementation": "CoSimulation"})
        _connectors(node, specs)
        _parameters(node, specs, values, name)
    links = ET.SubElement(system, _q("ssd", "Connections"))
    for a, (comp_a, specs_a, _) in components.items():
        for b, (comp_b, specs_b, _) in components.items():
            if a != b:
                for var in connections(specs_a, specs_b):
                    ET.SubElement(links, _q("ssd", "Connection"),
                                  {"startElement": comp_a, "startConnector": var,
                                   "endElement": comp_b, "endConnector": var})
    exp = ET.SubElement(root, _q("ssd", "DefaultExperiment"),
                        {"startTime": "0.0", "stopTime": repr(float(stop))})
    ann = ET.SubElement(ET.SubElement(exp, _q("ssd", "Annotations")), _q("ssc", "Annotation"),
                        {"type": "com.opensimulationplatform"})
    ET.SubElement(ET.SubElement(ann, _q("osp", "Algorithm")), _q("osp", "FixedStepAlgorithm"),
                  {"baseStepSize": repr(float(step))})
    ET.indent(root)
    path.parent.mkdir(parents=True, exist_ok=True)
    ET.ElementTree(root).write(path, encoding="UTF-8", xml_declaration=True)
    return path


def write_ssd(path: Path, fmu_dir: Path) -> Path:
    """Write the SSP 1.0 system of paper case C (30 N, 100 kg): SloshTank.fmu and
    RigidTank.fmu in ``fmu_dir`` (:func:`write_system_ssd`)."""
    case = paper_c_parameters()
    components = {fmu: (comp, VARIABLES[fmu], case[fmu]) for fmu, comp in PAPER_C_COMPONENTS.items()}
    return write_system_ssd(Path(path), fmu_dir, name="paper-c",
                            description="Paper case C: tank B pushed by 30 N sin(pi t), "
                                        "empty tank 100 kg, translation along x",
                            components=components, step=PAPER_C_STEP, stop=PAPER_C_STOP,
                            system_description="slosh FMU coupled to the rigid tank")


def write_tld_ssd(path: Path, fmu_dir: Path, system: TLDSystem | None = None,
                  fidelity: str = "sph", push_amplitude: float = TLD_FORCE,
                  push_omega: float | None = None, dx: float | None = TLD_DX,
                  sph: dict | None = None, stop: float = TLD_STOP) -> Path:
    """Write the SSP 1.0 system of a tuned liquid damper: ``<fmu_dir>/Structure.fmu`` (which
    must exist: its variables are read from it) carrying ``SloshTank.fmu``, the kinematics
    of the floor into the liquid, the slosh load back (same names), with the parameters of
    ``system`` (default :func:`~slosh_fmu.theory.tld.tank_b_damper`) forced by
    F0 sin(W t) (W default: the structure's natural frequency) (:func:`slosh_fmu.fmi.tld.tld_parameters`)."""
    system = system or tank_b_damper()
    slosh, structure = tld_parameters(system, fidelity, push_amplitude, push_omega, dx, sph)
    components = {"SloshTank": (TLD_COMPONENTS["SloshTank"], SLOSH_TANK_VARIABLES, slosh),
                  "Structure": (TLD_COMPONENTS["Structure"],
                                fmu_variables(Path(fmu_dir, "Structure.fmu")), structure)}
    description = (f"Tuned liquid damper: a {system.tank_length:g} m x {system.fill_depth:g} m "
                   f"tank of liquid ({fidelity}) on a structure of {system.mass:g} kg, "
                   f"{system.stiffness:.6g} N/m, zeta {system.zeta:g}, forced by "
                   f"{structure['push_amplitude']:g} N sin({structure['push_omega']:.6g} t)")
    return write_system_ssd(Path(path), fmu_dir, name="tld", description=description,
                            components=components, step=TLD_STEP, stop=stop,
                            system_description="slosh FMU riding on the structure FMU (C)")


def _connectors(node: ET.Element, specs) -> None:
    conns = ET.SubElement(node, _q("ssd", "Connectors"))
    for s in specs:
        if s.causality in ("input", "output"):
            c = ET.SubElement(conns, _q("ssd", "Connector"), {"name": s.name, "kind": s.causality})
            ET.SubElement(c, _q("ssc", s.type))


def _parameters(node: ET.Element, specs, values: dict, set_name: str) -> None:
    types = {s.name: s.type for s in specs if s.causality == "parameter"}
    unknown = sorted(set(values) - set(types))
    if unknown:
        raise KeyError(f"case parameters {unknown} are not parameters of the FMU")
    binding = ET.SubElement(ET.SubElement(node, _q("ssd", "ParameterBindings")),
                            _q("ssd", "ParameterBinding"))
    pset = ET.SubElement(ET.SubElement(binding, _q("ssd", "ParameterValues")),
                         _q("ssv", "ParameterSet"), {"version": "1.0", "name": set_name})
    params = ET.SubElement(pset, _q("ssv", "Parameters"))
    for name, value in values.items():
        p = ET.SubElement(params, _q("ssv", "Parameter"), {"name": name})
        text = value if types[name] == "String" else repr(value)
        ET.SubElement(p, _q("ssv", types[name]), {"value": str(text)})
