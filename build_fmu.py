"""Build the project's FMUs and its SSP systems.

    python build_fmu.py [--out dist] [--only NAME] [--no-ssd]

writes ``SloshTank.fmu``, ``RigidTank.fmu`` (FMI 2.0 co-simulation, pythonfmu 0.7.0),
``Structure.fmu`` (FMI 2.0 co-simulation in C, compiled with the system's C compiler) and
two SSP 1.0 systems: ``paper-c.ssd`` (SloshTank on RigidTank with the parameters of paper
case C, F0 = 30 N and m = 100 kg) and ``tld.ssd`` (SloshTank on the Structure FMU: a tuned
liquid damper, tank B on a 5000 kg structure tuned to its first sloshing mode) into the
folder ``--out`` (default ``dist``). ``--only`` builds only the FMUs named (repeatable;
an .ssd is then written when its FMUs are in the folder). The build itself is
:mod:`slosh_fmu.fmi.build`; the SSP files :mod:`slosh_fmu.fmi.ssp`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from slosh_fmu.fmi.build import FMU_NAMES, build_fmu
from slosh_fmu.fmi.ssp import write_ssd, write_tld_ssd

#: .ssd file -> (writer, the FMUs it references)
SYSTEMS = {"paper-c.ssd": (write_ssd, ("SloshTank", "RigidTank")),
           "tld.ssd": (write_tld_ssd, ("SloshTank", "Structure"))}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", default="dist", help="output folder (default: dist)")
    parser.add_argument("--only", choices=FMU_NAMES, action="append",
                        help="build only this FMU (repeatable)")
    parser.add_argument("--no-ssd", action="store_true", help="write no .ssd file")
    args = parser.parse_args(argv)
    out = Path(args.out)
    for name in args.only or FMU_NAMES:
        print(build_fmu(name, out))
    if not args.no_ssd:
        for ssd, (write, fmus) in SYSTEMS.items():
            if all((out / f"{f}.fmu").is_file() for f in fmus):
                print(write(out / ssd, out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
