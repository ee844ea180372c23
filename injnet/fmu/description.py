"""The modelDescription.xml of an exported circuit (FMI 2.0, model exchange).

Value references: the parameters in the order of the compiled model (inputs among them), then
the states, their derivatives, and the outputs that are not states. Names are the circuit's
dotted keys and result columns ("z.cd", "cv.p", "node[z.b].m", "der(node[z.b].m)"), so the
naming convention is "flat". Units are SI, each defined by its exponents of the SI base units.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

from ..core.units import _UREG

_BASE = {"kilogram": "kg", "meter": "m", "second": "s", "ampere": "A", "kelvin": "K",
         "mole": "mol", "candela": "cd", "radian": "rad"}
_ORDER = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass
class Variable:
    name: str
    description: str
    causality: str
    variability: str
    unit: str
    start: float | None = None
    initial: str | None = None
    nominal: float | None = None
    derivative: int | None = None  # 1-based index of the state this is the derivative of


def base_unit(unit: str) -> dict[str, str]:
    """The BaseUnit attributes of an SI unit string ("Pa" -> kg=1, m=-1, s=-2)."""
    quantity = _UREG.Quantity(1.0, unit.replace("^", "**")).to_base_units()
    exponents: dict[str, float] = {}
    for name, power in quantity.units._units.items():
        exponents[_BASE.get(name, name)] = exponents.get(_BASE.get(name, name), 0) + power
    unknown = [k for k in exponents if k not in _ORDER]
    if unknown:
        raise ValueError(f"unit {unit}: no SI base unit for {unknown[0]}")
    attributes = {k: f"{exponents[k]:g}" for k in _ORDER if exponents.get(k)}
    if abs(quantity.magnitude - 1.0) > 1e-12:
        attributes["factor"] = f"{quantity.magnitude:.17g}"
    return attributes


def derivative_unit(unit: str) -> str:
    return "1/s" if unit in ("", "1") else f"{unit}/s"


def model_description(identifier: str, name: str, description: str, guid: str, tool: str,
                      variables: list[Variable], outputs: list[int], states: list[int],
                      derivatives: list[int], sources: list[str], experiment: dict[str, float]
                      ) -> bytes:
    """The XML text. ``outputs``, ``states`` and ``derivatives`` are 1-based variable indices."""
    root = ET.Element("fmiModelDescription", {
        "fmiVersion": "2.0", "modelName": name, "guid": guid, "description": description,
        "generationTool": tool, "variableNamingConvention": "flat",
        "numberOfEventIndicators": "0"})
    me = ET.SubElement(root, "ModelExchange", {
        "modelIdentifier": identifier, "needsExecutionTool": "false",
        "completedIntegratorStepNotNeeded": "true", "canBeInstantiatedOnlyOncePerProcess": "false",
        "canNotUseMemoryManagementFunctions": "false", "canGetAndSetFMUstate": "false",
        "canSerializeFMUstate": "false", "providesDirectionalDerivative": "false"})
    files = ET.SubElement(me, "SourceFiles")
    for source in sources:
        ET.SubElement(files, "File", {"name": source})
    units = ET.SubElement(root, "UnitDefinitions")
    for unit in sorted({v.unit for v in variables if v.unit not in ("", "1")}):
        ET.SubElement(ET.SubElement(units, "Unit", {"name": unit}), "BaseUnit", base_unit(unit))
    categories = ET.SubElement(root, "LogCategories")
    for category, text in (("logError", "errors"), ("logAll", "everything else")):
        ET.SubElement(categories, "Category", {"name": category, "description": text})
    ET.SubElement(root, "DefaultExperiment", {k: f"{v:.17g}" for k, v in experiment.items()})
    model_variables = ET.SubElement(root, "ModelVariables")
    for reference, v in enumerate(variables):
        attributes = {"name": v.name, "valueReference": str(reference),
                      "causality": v.causality, "variability": v.variability}
        if v.description:
            attributes["description"] = v.description
        if v.initial:
            attributes["initial"] = v.initial
        element = ET.SubElement(model_variables, "ScalarVariable", attributes)
        real: dict[str, str] = {}
        if v.unit not in ("", "1"):
            real["unit"] = v.unit
        if v.start is not None:
            real["start"] = f"{v.start:.17g}"
        if v.nominal is not None:
            real["nominal"] = f"{v.nominal:.17g}"
        if v.derivative is not None:
            real["derivative"] = str(v.derivative)
        ET.SubElement(element, "Real", real)
    structure = ET.SubElement(root, "ModelStructure")
    if outputs:
        block = ET.SubElement(structure, "Outputs")
        for index in outputs:
            ET.SubElement(block, "Unknown", {"index": str(index)})
    if derivatives:
        block = ET.SubElement(structure, "Derivatives")
        for index in derivatives:
            ET.SubElement(block, "Unknown", {"index": str(index)})
    initial = sorted(set(outputs) | set(states) | set(derivatives))
    if initial:
        block = ET.SubElement(structure, "InitialUnknowns")
        for index in initial:
            ET.SubElement(block, "Unknown", {"index": str(index)})
    ET.indent(root)
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)
