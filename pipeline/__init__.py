"""Studies, calibration and the model-versus-measurement loop around dem_core.

Subpackages, lowest layer first (each imports only those before it): ``spec``
(what a study is), ``run`` (virtual tests, tasks, scheduling, the dataset),
``calibrate``, ``analysis`` and ``loop``, ``report``, ``workflow`` (a command
end to end) and ``cli``.
"""
__version__ = "0.1.0"
