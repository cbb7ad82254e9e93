"""Protocols: objects holding their parameters, each with one ``run()``."""

from .approach import ApproachProtocol
from .runner import RunResult
from .shear import ShearProtocol

__all__ = ["ApproachProtocol", "RunResult", "ShearProtocol"]
