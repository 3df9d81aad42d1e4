"""The study's vocabulary, defined once: every stage imports these names.

Particle and wall types with their LIGGGHTS atom-type ids, the contact pairs, the
feeding strategies with the inlets each one feeds through, the columns of the
case table and the figures the study produces.
"""

from __future__ import annotations

#: The two powders: active material (LiFePO4 agglomerates) and binder-carbon
#: (polypropylene + carbon nanofibres).
PARTICLE_TYPES = ("AM", "BC")
#: Every material with contact properties, in the order of the deck's per-type matrices.
MATERIAL_TYPES = (*PARTICLE_TYPES, "wall")
#: LIGGGHTS atom-type ids: the particles' ``type`` column in dumps, snapshots, sections.
ATOM_TYPES = {"AM": 1, "BC": 2, "wall": 3}
#: Particle type name by atom-type id (what a ``type`` column value means).
TYPE_NAMES = {ATOM_TYPES[t]: t for t in PARTICLE_TYPES}
#: The particle-particle pairs whose partial RDFs and coordination numbers are reported.
PARTICLE_PAIRS = tuple(f"{a}-{b}" for i, a in enumerate(PARTICLE_TYPES) for b in PARTICLE_TYPES[i:])

#: Feeding strategy -> the throat inlets (``geometry.json`` ``inlets``) it feeds through.
#: Premix and sequential feed both powders through the one premix inlet over both
#: screws (sequential alternates them in time); side by side feeds AM over the left
#: screw and BC over the right one.
FEEDING_INLETS = {
    "premix": {"AM": "premix", "BC": "premix"},
    "sequential": {"AM": "premix", "BC": "premix"},
    "side_by_side": {"AM": "am", "BC": "bc"},
}
FEEDING_STRATEGIES = tuple(FEEDING_INLETS)

#: Columns of the case table (``config/cases.tsv`` and ``results/<study>/cases.tsv``).
CASE_COLUMNS = ("case", "feeding", "cohesion", "rpm", "description")

#: The study's figures, in its order (each a PDF and a PNG under ``figures/``).
FIGURE_NAMES = (
    "fig2_geometry",
    "fig3_mixing",
    "fig4_filling",
    "fig5_cohesion",
    "fig6_speed",
    "fig7_coordination",
)
#: The supporting movies of each case (``movies/<case>_<movie>.gif``).
MOVIES = ("filling", "trajectory")

#: Where the reduction check writes (rules/invariance.smk): beside the studies' folders,
#: whatever the preset, since it compares the default's reductions with the paper's.
INVARIANCE_RESULTS = "results/invariance"
