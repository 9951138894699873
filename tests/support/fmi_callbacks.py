"""fmpy callback structures for tests that drive an FMU through FMI calls and read its log."""

from __future__ import annotations

from collections.abc import Callable

from fmpy.fmi2 import (
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)


def collecting_callbacks(record: Callable[[int, str], None]) -> fmi2CallbackFunctions:
    """Callbacks whose logger hands each message, decoded, with its status to ``record``;
    memory through fmpy's calloc/free. The structure keeps its C function objects alive."""

    def logger(env, instance, status, category, message):  # noqa: ANN001 - C callback
        record(status, message.decode(errors="replace"))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    return callbacks
