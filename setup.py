"""The package list, found: ``vbic_demo`` and every sub-package under ``app/``, plus the robots and presets.

setuptools' own discovery cannot name a package differently from its folder (``app/`` is installed as
``vbic_demo``), so the list is made here; everything else is in pyproject.toml.
"""

from setuptools import find_packages, setup

PACKAGES = [f"vbic_demo.{name}" for name in find_packages("app")]
setup(packages=["vbic_demo", *PACKAGES, "vbic_demo.robots", "vbic_demo.presets"])
