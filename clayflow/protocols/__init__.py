"""Protocols: objects holding their parameters, each with one ``run()``."""

from .approach import ApproachProtocol, ApproachResult

__all__ = ["ApproachProtocol", "ApproachResult"]
