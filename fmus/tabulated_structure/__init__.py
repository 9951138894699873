"""TabulatedStructure: double-bottom resistance read from force-penetration tables (e.g. FE)."""
