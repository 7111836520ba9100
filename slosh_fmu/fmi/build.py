"""Building the project's FMUs (FMI 2.0 co-simulation).

SloshTank and RigidTank (pythonfmu): each FMU carries its slave script (``models/``), their
shared bootstrap (``models/fmu_slave.py``) and a bundled copy of this package
(:mod:`slosh_fmu.fmi.bundle`); :func:`build_fmu` then completes the modelDescription.xml
from the variable tables (:mod:`slosh_fmu.fmi.model_description`).

Structure (C, no Python inside): ``models/structure/build.py`` compiles ``structure.c``
with the system's C compiler and zips it with its hand-written modelDescription.xml;
:func:`build_fmu` runs that script's ``build_structure_fmu``.

The sources of all three live in ``models/`` beside the package; an installed wheel ships
a copy of them inside it (``slosh_fmu/fmi/model_sources``, :data:`MODELS`).
"""

from __future__ import annotations

import importlib.util
import sys
import tempfile
import zipfile
from pathlib import Path

from pythonfmu.builder import FmuBuilder

from .bundle import BUNDLE_PREFIX, write_bundle
from .model_description import postprocess_model_description, rewrite_member
from .variables import RIGID_TANK_VARIABLES, SLOSH_TANK_VARIABLES

#: The folder of the slave scripts: the checkout's ``models/``, or in an installed wheel the
#: copy that ships inside the package (``slosh_fmu/fmi/model_sources``, see pyproject.toml).
_CHECKOUT_MODELS = Path(__file__).resolve().parents[2] / "models"
MODELS = (_CHECKOUT_MODELS if (_CHECKOUT_MODELS / "fmu_slave.py").is_file()
          else Path(__file__).resolve().parent / "model_sources")
#: FMU name -> slave script.
SCRIPTS = {"SloshTank": MODELS / "slosh_tank.py", "RigidTank": MODELS / "rigid_tank.py"}
#: The scripts' shared bootstrap (finding the bundle, the FMI boundary), shipped beside them.
SLAVE_COMMON = MODELS / "fmu_slave.py"
#: The C FMU's build script (``build_structure_fmu(out_dir)``).
STRUCTURE_BUILD = MODELS / "structure" / "build.py"
#: Every FMU this module builds: the pythonfmu slaves and the C structure.
FMU_NAMES = tuple(sorted(SCRIPTS)) + ("Structure",)
#: FMU name -> its variable table.
VARIABLES = {"SloshTank": SLOSH_TANK_VARIABLES, "RigidTank": RIGID_TANK_VARIABLES}
#: CoSimulation capabilities (pythonfmu's FMI2_MODEL_OPTIONS names).
FMU_OPTIONS = dict(canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                   canHandleVariableCommunicationStepSize=True, needsExecutionTool=True)


def structure_builder():
    """The module ``models/structure/build.py`` (loaded from its path: a script beside the
    package, not part of it); raises :class:`FileNotFoundError` naming the path when the
    sources are not there (an installed package without the project's checkout)."""
    if not STRUCTURE_BUILD.is_file():
        raise FileNotFoundError(f"the Structure FMU's sources are not at {STRUCTURE_BUILD.parent}: "
                                "building it needs a checkout of the project")
    spec = importlib.util.spec_from_file_location("slosh_fmu_structure_build", STRUCTURE_BUILD)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def structure_guid() -> str:
    """The GUID the Structure FMU built from the current sources carries (its
    modelDescription and C source hashed: ``models/structure/build.py`` ``model_guid``)."""
    b = structure_builder()
    return b.model_guid(b.MODEL_DESCRIPTION.read_text(encoding="utf-8"), b.SOURCE.read_bytes())


def build_fmu(name: str, out: Path) -> Path:
    """Build ``<out>/<name>.fmu``: a pythonfmu slave from its script and the bundle
    (post-processed), or the C Structure FMU with the system's C compiler."""
    out = Path(out)
    if name == "Structure":
        return Path(structure_builder().build_structure_fmu(out))
    if name not in SCRIPTS:
        raise ValueError(f"no FMU named {name!r}; the FMUs are {list(FMU_NAMES)}")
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
        if mod.startswith(BUNDLE_PREFIX) or mod in (SCRIPTS[name].stem, SLAVE_COMMON.stem):
            del sys.modules[mod]
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml")
    rewrite_member(fmu, "modelDescription.xml", postprocess_model_description(xml, VARIABLES[name]))
    return fmu
