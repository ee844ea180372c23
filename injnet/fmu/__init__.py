"""FMU export: a circuit as an FMI 2.0 model-exchange FMU (``injnet export-fmu``)."""

from .export import FmuExport, export_fmu

__all__ = ["FmuExport", "export_fmu"]
