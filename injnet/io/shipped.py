"""The models shipped with injnet (the package ``injnet.models``): found by name anywhere.

``injnet simulate solenoid_injector`` runs the installed copy; a path to a file is always
taken first, so a user's own ``solenoid_injector.yaml`` in the working directory wins.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

import yaml

from ..core.errors import CircuitError, suggest


def shipped_models() -> dict[str, Path]:
    """Every shipped model by name (the file's stem), sorted."""
    folder = resources.files("injnet.models")
    return {Path(f.name).stem: Path(str(f)) for f in sorted(folder.iterdir(), key=lambda f: f.name)
            if f.name.endswith(".yaml")}


def model_description(path: Path) -> str:
    """The model's one-line ``description:`` (empty when it has none)."""
    data = yaml.safe_load(path.read_text())
    return str(data.get("description", "")) if isinstance(data, dict) else ""


def circuit_file(name_or_path: str | Path) -> Path:
    """The circuit file a command was given: an existing path, else a shipped model's name
    (with or without ``.yaml``). A bare name that is neither gets a clear error naming the
    nearest models; a path is left to the loader (which says it cannot read it)."""
    path = Path(name_or_path)
    if path.exists() or path.parent != Path("."):
        return path
    models = shipped_models()
    stem = path.name[:-5] if path.name.endswith(".yaml") else path.name
    if stem in models:
        return models[stem]
    if path.suffix:
        return path
    raise CircuitError(f"no circuit file '{name_or_path}' and no shipped model of that name"
                       f"{suggest(stem, models)} (`injnet models` lists them)")
