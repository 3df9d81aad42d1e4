"""The reduction (invariance) check, a stage of its own: does a preset's reduction keep the
study's material and its comparisons?

One small reference configuration, confined and driven the way the screws drive
the paste, is run at the study's reduction (the paper preset) and at another
preset's (the default), with the project's contact model and config values: a
cohesive AM/BC plug in a vertical barrel tube is pushed by a flat piston at the
screw flight-tip speed through a converging cone (the die) into the filament
tube, open at its far end. The metrics of the last state are those the study
reports, in the filament section (porosity, BC-BC coordination number, AM-AM RDF
first-peak height), the study's "dense suspension flow" criterion (BC particles
without contact, solid fractions) and the measured overlaps; ``check.compare``
gives the relative differences and whether they are within ``check.TOLERANCE``.

Stages (SI units, z up; the motion runs in segments, one LIGGGHTS launch each from the
restart of the one before, so that a killed run resumes, ``segments``):

1. *insertion*: the premixed plug (number fractions from the formulation) is
   inserted loose (``insert/pack``, volume fraction ~0.3) in a tall barrel and the
   cone, the die exit closed by a lid;
2. *compaction*: the piston pushes the loose plug down (at ``compaction_speed_factor``
   times the tip speed) until its mean solid fraction in barrel and cone is the
   packed-plug fraction of config (``feed.packing_fraction``, 0.55), backs off by
   ``unload`` (the plug's elastic rebound, so little stress is left on the lid) and
   rests (``hold_time``). This stage runs once, with ``prepare_preset``'s materials
   (the study's): both runs start from the same particles at the same positions, a
   plug at rest in the study's material;
3. per preset: the plug is read in (``read_data``), the lid is gone and the
   filament tube is open; a short relaxation with the piston at rest (the same
   physical time for both, a few thousand steps at the study's reduction), then
   the stroke of ``travel`` at the tip speed. Both presets see the same physical
   times, so the default's longer time step means proportionally fewer steps.

Geometry: the filament tube spans ``-filament_length <= z <= 0`` (z = 0 is the die
exit), the cone ``0 <= z <= cone_height``, the barrel tube above it. LIGGGHTS sees
every height shifted by ``meshes.Z_OFFSET``.

Modules, in the order a check uses them:

- ``configuration``: the die (``Die``), the protocol (``Protocol``, ``FULL``,
  ``QUICK``), the piston speed from the case table and the lab geometry
  (``piston_speed``) and a preset's materials, time step and numerics
  (``run_settings``);
- ``meshes``: the die's wall meshes (``die_meshes``), checked and written as STL
  (``write_meshes``), and the simulation box;
- ``decks``: the LIGGGHTS decks of the insertion and of the piston's phases, and
  the ``read_data`` file of a plug;
- ``segments``: a motion run cut in segments, their records and where a killed run
  resumes;
- ``running``: LIGGGHTS in a run folder (``run_liggghts``), a motion run in segments
  (``run_motion``) and stages 1 and 2 (``prepare_plug``);
- ``analysis``: the metrics of a state (``analyse``: solid fractions, overlaps,
  coordination, RDF) and the study's criterion (``criteria``);
- ``check``: stage 3 for one preset (``run_one``), the comparison (``compare``),
  the check (``run_check``) and the stiffness sweep (``with_divisor``,
  ``run_sweep``);
- ``report``: the Markdown tables of a check (``markdown_table``), of a sweep
  (``sweep_table``) and of a comparison check (``comparison_table``);
- ``comparisons``: the arithmetic of the comparison check (means and spreads over
  seeds, differences, the verdict kept / not kept / undecided, the largest kept divisor);
- ``jobs``: what the workflow rules run (rules/invariance.smk): a plug per cohesion set
  and packing seed (``plug_job``), a run per plug, reduction and drive (``run_job``) and
  a comparison check assembled from the runs (``check_job``).

The workflow targets ``invariance``, ``invariance_quick`` and ``invariance_speed`` run the
comparison check (docs/model.md, "The reduction check"); ``bench/invariance.py`` is the
command line of the single-plug check and its stiffness sweep.
"""
