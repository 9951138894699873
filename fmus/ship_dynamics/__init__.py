"""ShipDynamics: 6-DoF external dynamics of a ship (FMI-free physics and its FMU adapter)."""
