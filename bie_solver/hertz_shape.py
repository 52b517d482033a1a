"""Former name of :mod:`bie_solver.hertz_model`, kept until no caller imports it.

Importing a submodule binds it to the package attribute of the same name, and the package
exports the *function* ``bie_solver.hertz_shape``; so while a caller still imports this
module (``importlib.import_module("bie_solver.hertz_shape")``), the module forwards calls
to the function, and ``bie_solver.hertz_shape(a0, t_end)`` keeps working whichever object
the attribute holds.  New code imports :mod:`bie_solver.hertz_model`.
"""
from __future__ import annotations

import sys
import types

from .hertz_model import *  # the former module's public names
from .hertz_model import __all__, hertz_shape  # noqa: F401
from .result import Result


class _CallableModule(types.ModuleType):
    """Module type whose call is :func:`bie_solver.hertz_model.hertz_shape`."""

    def __call__(self, *args, **kwargs) -> Result:
        return hertz_shape(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule
