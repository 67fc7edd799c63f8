"""Tolerances that several engines' tests hold alike: one value, one reason, one place.

Each engine's own tolerances (its route to the matrices, its integrator) stay beside its tests;
these are the ones whose error has the same cause in every engine.
"""

from harness.check.compare import Tolerance

#: A unit state of 1e-6 m or rad: small enough that the pitch geometry's sin differs from its
#: argument by 2e-13 relative, large enough that round-off of the engines' float64 positions
#: and element lengths (~1e-16 of 0.3-3 m) stays 3e-11 .. 3e-10 of it.
MAPPING_STEP = 1e-6
#: How a unit state moves an engine's points, element lengths and read-back coordinates.
MAPPING = Tolerance("MAPPING_RTOL", 1e-9, "a 1e-6 unit state: sin of a pitch differs from its "
                    "argument by 2e-13 relative, slides move exactly; lengths and positions "
                    "are float64 of up to 3 m over 1e-6 (<= 3e-10 relative)")
#: An engine's eigenvalues against those of the assembler's matrices.
EIGENVALUE = Tolerance("EIGENVALUE_RTOL", 1e-8, "eigenvalues of matrices that agree to the "
                       "loosest engine's matrix tolerance (MuJoCo's finite differences, 1e-9, "
                       "measured 4e-11) times the vehicles' eigenvalue condition (< 1e1); "
                       "measured 1e-11 (MuJoCo), 6e-15 (Exudyn), 1e-15 (Drake)")
