"""Lazy ``"module:attribute"`` references, for registries whose entries import heavy code."""

from __future__ import annotations

import importlib


def resolve(reference: str) -> object:
    """The object named by ``"package.module:attribute"``, importing the module."""
    module_name, _, attribute = reference.partition(":")
    return getattr(importlib.import_module(module_name), attribute)
