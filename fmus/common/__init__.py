"""Shared, FMI-free building blocks of every groundsim FMU: frames, units, variable specs.

``fmus`` itself is a namespace package (no ``__init__.py``) on purpose: each FMU ships only
``fmus/common`` and its own model folder in its resources, and several FMUs loaded into one
Python process then extend the same namespace instead of shadowing each other.
"""
