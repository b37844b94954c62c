"""UniDiffGrasp Python layer: task messages and the synthetic world."""

__version__ = "0.1.0"
