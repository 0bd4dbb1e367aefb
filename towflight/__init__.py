"""towflight: a body towed by an aircraft on a long, thin, elastic cable.

The model is Chin, May and Connell, "A numerical model of a towed cable-body system":
the cable PDEs (1)-(6) on an implicit box scheme, a towed body at the lower end and a tow
point (prescribed path or a JSBSim aircraft) at the upper end.
"""

__version__ = "0.1.0"
