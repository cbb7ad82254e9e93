"""Protocols: objects holding their parameters that write a standalone deck; one runner runs
them (:func:`clayflow.protocols.runner.run`), the registry names them."""
