"""The FMUs for the test modules that co-simulate: built once per test session into the
session's base temporary folder (:func:`slosh_fmu.cosim.run.ensure_fmus` skips a build
when the FMUs there carry the package's current sources). Import the fixture:

    from shared_fmus import shared_fmu_dir  # noqa: F401   (the fixture ``fmu_dir``)
"""

import pytest

from slosh_fmu.cosim.run import ensure_fmus


@pytest.fixture(scope="module", name="fmu_dir")
def shared_fmu_dir(tmp_path_factory):
    d = tmp_path_factory.getbasetemp() / "shared-fmus"
    ensure_fmus(d)
    return d
