"""The constants every scheme of :mod:`bie_solver` shares (one definition per package).

``BETA`` is the paper's rounded eigenvalue; the scales use it (``a_cr`` is built with it,
docs/formulation.md, "Scales"), so every scheme must use the same value, not the computed
``bie_solver.critical_eigenvalue() = 1.5660051``
(docs/methods.md, "The steady eigenproblem").  ``C_T`` is the coefficient of the thermal
term of the dimensionless contact equation (docs/errata.md, erratum 4).  ``fem_reference`` keeps
its own copy of
``BETA``: the two solvers do not import each other.
"""

from __future__ import annotations

__all__ = ["BETA", "C_T"]

#: The paper's rounded eigenvalue ``beta`` (dimensionless), used by the scales.
BETA: float = 1.566
#: Thermal coefficient ``c_T = 1 / (4 beta)`` of the contact equation (dimensionless).
C_T: float = 1.0 / (4.0 * BETA)
