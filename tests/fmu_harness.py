"""One FMU instance over fmpy's low-level API with its log recorded: the harness the FMU
tests share (test_fmu_slosh, test_fmu_rigid, test_failures)."""

from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)

OK = 0
STATUS = ("status_code", "status_message")


class Instance:
    """One FMU instance with a logger that records (status, category, message);
    ``logging_on`` is the ``loggingOn`` of fmi2Instantiate (debug logging). ``outputs``:
    the names of the model's outputs (all but ``status_code`` and ``status_message``,
    which :meth:`status` reads)."""

    def __init__(self, unzipdir, name="inst", logging_on=True):
        md = read_model_description(str(unzipdir))
        self.vars = {v.name: v for v in md.modelVariables}
        # the model's outputs; the status outputs (which a refused step changes) apart
        self.outputs = [v.name for v in md.modelVariables
                        if v.causality == "output" and v.name not in STATUS]
        self.messages = []
        self._cb = fmi2CallbackFunctions()
        self._cb.logger = fmi2CallbackLoggerTYPE(self._log)
        self._cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self._cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzipdir),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self._cb, loggingOn=logging_on)

    def _log(self, env, instance, status, category, message):
        self.messages.append((status, (category or b"").decode(), (message or b"").decode()))

    def log_text(self):
        return "\n".join(m for _, _, m in self.messages)

    def set(self, **values):
        for name, value in values.items():
            v = self.vars[name]
            setter = {"Real": self.fmu.setReal, "Integer": self.fmu.setInteger,
                      "String": self.fmu.setString}[v.type]
            setter([v.valueReference], [value])

    def get(self, *names):
        """The values of ``names`` (Real, Integer or String), as a list."""
        return [self.value(n) for n in names]

    def value(self, name):
        v = self.vars[name]
        if v.type == "String":
            return self.fmu.getString([v.valueReference])[0].decode()
        return {"Real": self.fmu.getReal, "Integer": self.fmu.getInteger}[v.type]([v.valueReference])[0]

    def status(self):
        """The FMU's (status_code, status_message)."""
        return self.value("status_code"), self.value("status_message")

    def init(self, **values):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(**values)
        self.fmu.exitInitializationMode()

    def all_outputs(self):
        return tuple(self.get(*self.outputs))

    def step(self, t, h):
        """The doStep status (OK or the status of the FMICallException)."""
        try:
            self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            return OK
        except FMICallException as exc:
            return exc.status

    def free(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
