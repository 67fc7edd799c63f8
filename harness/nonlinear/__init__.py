"""The nonlinear reference: the exact planar equations of motion of a description's geometry.

The engines are nonlinear (bodies rotate, springs act along the line between their ends), the
paper's equations are linear. This package derives the exact equations of the same geometry
the engines build (``harness.engines.geometry``: bodies at their levels, every element between
two sites on its vertical line) with ``sympy.physics.mechanics`` (``equations``), solves the
free lengths that make the described pose the static equilibrium (``statics``), integrates them
by two independent high-order methods whose disagreement is the reference's error bar
(``integrate``), and linearises them symbolically (``linearise``), which at the paper's heights
must give the deformation method's matrices exactly. ``validity`` measures, on a ladder of road
amplitudes, where the linear equations stop being good enough.
"""
