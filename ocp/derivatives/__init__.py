"""How the NLP's derivatives are formed and evaluated.

:mod:`.structured` assembles the NLP's gradient, Jacobian and Hessian from one interval's
derivatives, :mod:`.stage` gives the same in fatrop's stage layout, :mod:`.codegen` compiles
small CasADi functions to C with an on-disk cache, and :mod:`.scaling` scales variables and
rows.
"""
