"""Lazy ``"module:attribute"`` references, for registries whose entries import heavy code."""

from __future__ import annotations

import importlib


def resolve(reference: str) -> object:
    """The object named by ``"package.module:attribute"``, importing the module."""
    module_name, _, attribute = reference.partition(":")
    return getattr(importlib.import_module(module_name), attribute)


def instantiate(kind: str, registry: dict[str, str], name: str) -> object:
    """A new instance of the registry entry ``name`` (``kind`` names it in errors).

    Raises:
        UnknownNameError: ``name`` is not a key of ``registry`` (lists the valid ones).
    """
    from mp_ompl.errors import UnknownNameError

    if name not in registry:
        raise UnknownNameError(kind, name, registry)
    return resolve(registry[name])()
