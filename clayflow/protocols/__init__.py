"""Protocols: objects holding their parameters, each with one ``run()``."""

from .approach import ApproachProtocol
from .assembly_build import BuildAssembly
from .assembly_compress import IsotropicCompression, OedometricCompression
from .assembly_nve import FreeDynamics
from .assembly_settle import SettleProtocol
from .assembly_shear import SampleShear
from .runner import RunResult
from .shear import ShearProtocol

__all__ = ["ApproachProtocol", "BuildAssembly", "FreeDynamics", "IsotropicCompression",
           "OedometricCompression", "RunResult", "SampleShear", "SettleProtocol", "ShearProtocol"]
