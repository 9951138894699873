"""Seabed FMU physics: hull panel mesh, rock contact search, soft sea bed (FMI-free)."""
