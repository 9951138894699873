"""groundsim orchestrator: builds the FMUs, couples them (fmpy master or direct mode), runs scenarios."""

__version__ = "0.1.0"
