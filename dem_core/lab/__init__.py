"""The virtual laboratory: UCS, biaxial ("triaxial" in 2D) and Brazilian tests.

Each test takes a bonded specimen (a fresh Simulation from
``dem_core.specimen.build_specimen``), loads it with rigid platens and returns a
``LabResult`` with stress-strain histories and the crack log. Stresses are
compression-positive [Pa]; strains are compression-positive [-].
"""
from dem_core.lab.biaxial import biaxial
from dem_core.lab.brazilian import brazilian
from dem_core.lab.loading import LabResult, Loading
from dem_core.lab.ucs import ucs

__all__ = ["LabResult", "Loading", "biaxial", "brazilian", "ucs"]
