"""injnet: acausal component-network modelling of fuel-injection systems.

    >>> import injnet
    >>> results = injnet.simulate("control_volume")  # a shipped model by name, or a file
    >>> results["cv.p"]            # control-volume pressure [Pa] on the output grid
    >>> compiled = injnet.compile("control_volume")                # compile once ...
    >>> compiled.simulate(overrides={"rail.p": "100 MPa"})        # ... run many times
    >>> injnet.linearize(compiled).modes                          # natural frequencies at rest
"""

import logging  # noqa: I001  (the package imports below keep their order: components first)

from . import components  # noqa: E402,F401,I001  (registers the component library)
from ._version import __version__
from .api import compile, load_circuit, simulate  # noqa: A004
from .compiler.model import Model
from .core.circuit import Circuit
from .core.errors import CircuitError, InjnetError, SolverError, StructureError
from .solver.compiled import CompiledCircuit
from .core.results import Results
from .io.plotting import plot_results
from .io.results_file import load_results, save_results
from .solver.config import RunConfig
from .solver.simulate import Simulator

__all__ = [
    "Circuit", "CircuitError", "CompiledCircuit", "FitResult", "InjnetError", "LinearModel",
    "Mode", "Model", "Results", "RunConfig", "Simulator", "SolverError", "StructureError",
    "compile", "compile_circuit", "fit", "linearize", "load_circuit", "load_results",
    "plot_results", "save_results", "simulate", "__version__",
]

# quiet unless the application asks: the CLI prints the "injnet" logger's lines on stderr
logging.getLogger("injnet").addHandler(logging.NullHandler())

#: names of the analyses and the compiler, imported when first used (a run that loads its
#: model from the cache does not wait for them)
_LATER = {"compile_circuit": "compiler.dae", "LinearModel": "analysis.linear", "Mode": "analysis.linear",
          "linearize": "analysis.linear", "FitResult": "analysis.fit", "fit": "analysis.fit"}


def __getattr__(name: str) -> object:
    if name in _LATER:
        import importlib

        value = getattr(importlib.import_module(f".{_LATER[name]}", __name__), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'injnet' has no attribute '{name}'")


def __dir__() -> list[str]:
    return sorted({*globals(), *_LATER})
