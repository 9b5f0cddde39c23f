"""armlab: interactive lecture lab for model-based nonlinear robot arm control."""

__version__ = "0.1.0"
