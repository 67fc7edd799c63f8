"""crosscheck: a cross-validation harness for multibody simulators.

The linear equations of motion ``M q'' + K q' + S q = G u' + H u + f(t)`` of a lumped
pitch-plane vehicle are assembled by the generalised deformation method of Ferenczi (1975)
and checked against independent MuJoCo and Exudyn models of the same vehicle.
"""

__version__ = "0.1.0"
