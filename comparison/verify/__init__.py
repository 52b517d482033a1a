"""The verification dossier behind ``crosscheck verify``.

* :mod:`~comparison.verify.catalogue`: every case (:func:`all_cases`), in index order;
* :mod:`~comparison.verify.fe_cases`, :mod:`~comparison.verify.bie_cases`,
  :mod:`~comparison.verify.published`, :mod:`~comparison.verify.tables_case`,
  :mod:`~comparison.verify.scene_cases`: the cases' runs, each returning its checked
  quantities (:mod:`~comparison.verify.quantity`) and the series of its figures;
* :mod:`~comparison.verify.references`: the closed-form and published references;
* :mod:`~comparison.verify.engine`: the cases through the executor and the sweep store
  (a rerun reuses what is stored);
* :mod:`~comparison.verify.dossier`, :mod:`~comparison.verify.figures`,
  :mod:`~comparison.verify.numbers`: the pages, their figures and the rounding rule.

The closed-form tests call the same case functions (``tests/test_fem_hertz.py`` and the
others named in docs/verification.md), so the dossier and the test suite share one
reference and one tolerance per quantity.
"""
