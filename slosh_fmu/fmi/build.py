"""Building the slosh and rigid-tank FMUs (FMI 2.0 co-simulation, pythonfmu).

Each FMU carries its slave script (``models/``), their shared bootstrap
(``models/fmu_slave.py``) and a bundled copy of this package (:mod:`slosh_fmu.fmi.bundle`);
:func:`build_fmu` then completes the modelDescription.xml from the variable tables
(:mod:`slosh_fmu.fmi.model_description`).
"""

from __future__ import annotations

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
#: FMU name -> its variable table.
VARIABLES = {"SloshTank": SLOSH_TANK_VARIABLES, "RigidTank": RIGID_TANK_VARIABLES}
#: CoSimulation capabilities (pythonfmu's FMI2_MODEL_OPTIONS names).
FMU_OPTIONS = dict(canGetAndSetFMUstate=True, canSerializeFMUstate=True,
                   canHandleVariableCommunicationStepSize=True, needsExecutionTool=True)


def build_fmu(name: str, out: Path) -> Path:
    """Build ``<out>/<name>.fmu`` from its slave script and the bundle; post-process it."""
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
