"""The study's named cases (physics.md §3): screen curvatures, arm loads, attachment points.

The paper's own numbers were lost; these are chosen around the reference blade
(:meth:`wiperrs.Blade.reference`), which is designed for the nominal values.
"""

from __future__ import annotations

#: Screen curvature along the blade line (1/m) of the nominal screen: radius 2 m, a typical
#: windscreen across its width (G).
NOMINAL_CURVATURE = 0.5
#: Low, nominal and high screen curvature (1/m): radii 5 m, 2 m and 1.25 m.
CURVATURES = (0.2, NOMINAL_CURVATURE, 0.8)
#: Arm loads (N): the study's 10–20 N range (physics.md parameter table).
LOADS = (10.0, 15.0, 20.0)
#: Nominal arm load (N).
NOMINAL_LOAD = 15.0
#: Attachment points as a fraction of the length from the heel: heel-biased, central,
#: tip-biased.
ATTACHMENTS = (0.42, 0.5, 0.58)
#: Nominal (central) attachment.
NOMINAL_ATTACHMENT = 0.5

#: Names of the three entries of each tuple, in order.
CURVATURE_NAMES = ("low", "nominal", "high")
LOAD_NAMES = ("low", "nominal", "high")
ATTACHMENT_NAMES = ("heel-biased", "central", "tip-biased")
