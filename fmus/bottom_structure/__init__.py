"""BottomStructure: closed-form upper-bound mechanics of a double bottom raked by a rock."""
