"""Package discovery (the project's metadata is in pyproject.toml).

Every package under ``injnet/`` is found, and the two top-level folders of the repository that
install under it: the component library ``components/`` as ``injnet.components`` and the
shipped models ``models/`` as ``injnet.models`` (one import root). A new subpackage needs no
list to be kept: ``.ci/run`` installs the built wheel and imports every module from it.
"""

from setuptools import find_packages, setup

FOLDERS = {"injnet": "injnet", "injnet.components": "components", "injnet.models": "models"}

setup(
    packages=[name for root, folder in FOLDERS.items()
              for name in (root, *(f"{root}.{sub}" for sub in find_packages(folder)))],
    package_dir=FOLDERS,
)
