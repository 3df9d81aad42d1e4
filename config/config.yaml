# Default study: what `snakemake --cores 2` runs. All five cases of the study
# (config/cases.tsv) and every figure, at a laptop scale. Every reduction
# against the physical system is listed under `reductions` and `geometry` and
# is recorded, with the dimensionless groups it changes, in each run.json.
# SI units throughout.

study:
  name: default
  preset: default
  description: >-
    Laptop scale: the study's extruder scaled to a 60 um outlet, only the tip
    end of the screws modelled, a 120 um filament tube, flood-fed at the cut plane and
    starting packed, stiffness divided by 1e6 with
    cohesion and gravity alike (the study's statics kept; its reduction fails
    the invariance check against the study's, docs/model.md), at most 4 screw
    revolutions.
  # Seed of every random choice (insertion); same config and rank count, same result.
  seed: 20261214
  # Cases that leave rule all for the second command, `snakemake --cores 2 speed`, with
  # every figure that compares one of them (Figs. 6-7). Case E (50 rpm) needs ten times
  # the steps of a 500 rpm case for the same revolutions: alone it takes longer than the
  # four other cases together, so the laptop study's first command runs A-D.
  speed_cases: [E]

cases: config/cases.tsv
# Optional sweeps: each adds cases derived from a base case with one parameter
# varied, e.g. {base: C, parameter: rpm, values: [100, 250]} adds C_rpm100, C_rpm250.
sweeps: []

formulation:
  # Experimental formulation (docs/model.md). AM = LiFePO4; BC = polypropylene + carbon nanofibres.
  components:
    LFP: {density: 3510.0, mass_fraction: 0.65}  # LiFePO4, 3.51 g/cm3
    PP: {density: 900.0, mass_fraction: 0.28}  # polypropylene binder, 0.90 g/cm3
    CNF: {density: 1900.0, mass_fraction: 0.07}  # carbon nanofibres, 1.90 g/cm3
  am_components: [LFP]

materials:
  AM:
    diameter: 10.0e-6  # LFP agglomerates (docs/model.md)
    # LiFePO4 first-principles elastic constants: E ~ 125 GPa, nu 0.25-0.3
    # (Maxisch & Ceder, Phys. Rev. B 73, 174112, 2006).
    youngs_modulus: 1.25e+11
    poisson_ratio: 0.25
  BC:
    diameter: 5.0e-6  # binder-carbon, half the AM size so it can form a continuous phase
    # "Fluid-like solid": soft and nearly incompressible. 0.5 GPa, a third of
    # solid PP's ~1.5 GPa, for a PP-carbon composite near its melt; nu 0.45
    # (PP ~0.42, raised towards the incompressible melt). The study's value is unknown.
    youngs_modulus: 5.0e+8
    poisson_ratio: 0.45
  wall:
    # Stainless steel X39CrMo17-1 (docs/model.md).
    youngs_modulus: 2.0e+11
    poisson_ratio: 0.28

# Contact parameters per type pair. The study's table is not available; each
# value is chosen as reasoned here. wall-wall is never used (meshes do not
# collide) but LIGGGHTS needs the full matrix.
contact:
  restitution:
    # LFP agglomerates: inelastic ceramic contacts (typical DEM range 0.3-0.6).
    AM-AM: 0.5
    # Any contact with molten polymer dissipates almost all normal energy;
    # 0.1 stays above LIGGGHTS's lower bound of 0.05.
    AM-BC: 0.1
    BC-BC: 0.1
    AM-wall: 0.5
    BC-wall: 0.1
    wall-wall: 0.5
  friction:
    AM-AM: 0.5  # rough ceramic agglomerates
    AM-BC: 0.3  # polymer-coated contact
    BC-BC: 0.3  # polymer-polymer
    AM-wall: 0.3  # ceramic on polished steel
    BC-wall: 0.2  # polymer melt on polished steel
    wall-wall: 0.3
  rolling_friction:
    AM-AM: 0.1  # irregular agglomerates resist rolling
    AM-BC: 0.05
    BC-BC: 0.05
    AM-wall: 0.05
    BC-wall: 0.05
    wall-wall: 0.05

# Cohesion energy density (J/m3) sets, chosen per case by name. Values are for
# the study's stiffness (E/1000); a preset at another stiffness divisor scales
# them by reductions.cohesion_exponent (materials.simulated_materials). They are
# set by one criterion on one paste (cohesion_criterion below), never by how a
# case comparison comes out; rule all refuses a set that misses it.
# Low: BC-BC 9.6e3, the smallest round value that meets the criterion (9.58e3;
# `python -m cathode_dem.simulate.cohesion_criterion` prints it); resting overlap
# 0.021 R*. AM-BC as BC-BC: the binder wets the AM agglomerates, and the contact is
# the same molten polymer. High: three times the low AM-BC and BC-BC, standing in
# for a more viscous melt (lower extrusion temperature), the ratio of the earlier
# estimate, for which no source gives another; resting overlap 0.187 R* (below the
# criterion's 0.2). BC-wall: half the low BC-BC in both sets. The criterion's wall
# argument: the paste must slip along the polished steel of barrel, die and
# filament tube rather than tear inside itself (a paste that sticks to the wall
# more than to itself is held in the filament tube by the wall, which the lab's
# filament, landing on a belt, never is), so the wall's work of adhesion stays
# below the paste's own; a half keeps it clearly below without a source for the
# value. Melt viscosity does not change the steel, hence the same BC-wall in both.
# AM-AM carries no binder, hence no cohesion.
cohesion:
  low:
    AM-AM: 0.0
    AM-BC: 9.6e+3
    BC-BC: 9.6e+3
    AM-wall: 0.0
    BC-wall: 4.8e+3
    wall-wall: 0.0
  high:
    AM-AM: 0.0
    AM-BC: 2.88e+4
    BC-BC: 2.88e+4
    AM-wall: 0.0
    BC-wall: 4.8e+3
    wall-wall: 0.0

# The requirement every cohesion set must meet (simulate/cohesion_criterion.py): the
# extrudate carries its own weight as it leaves the die. Rumpf's tensile strength
# phi Z F_po / (pi d_BC^2), with F_po the BC-BC pull-off force of the sjkr + Hertz
# contact at the study's stiffness, must reach safety_factor times the weight stress
# phi rho_s g L of the filament hanging a length L below the die (phi cancels).
cohesion_criterion:
  # Rumpf's estimate loads every contact of a cross-section to its pull-off force at
  # once; a packing fails progressively from its weakest contacts, and the filament
  # is stretched while it swings and is drawn, not only hung. Twice the static
  # weight asks the estimate to hold with that margin.
  safety_factor: 2.0
  # BC-BC coordination of the extruded filament at the study's reduction: 3.0-3.4
  # measured in the plug's section (docs/model.md); the lower end, where the paste
  # leaves the die and relaxes.
  coordination_number: 3.0
  # The filament section the study adds after the die: 5 outlet diameters of 60 um,
  # the longest free span of extrudate the model has. A property of the studied
  # process, not of a preset's filament tube, so it is written here.
  hanging_length: 3.0e-4
  # Hertz and sjkr hold for overlaps small against R*; above a fifth the contact law
  # is far outside its range (DEM practice keeps overlaps near 1 %).
  max_resting_overlap_over_radius: 0.2

reductions:
  # Young's moduli of all materials are divided by this (the study: 1000).
  stiffness_divisor: 1.0e+6
  # With CED scaled as E (exponent 1) every static force (contact, cohesion) falls
  # by the same 1000 against the study; gravity falls alike (gravity_factor), so
  # every static group of the study is kept: cohesive overlap, CED/E*, gravity
  # overlap and the Bond number. What moves is inertia against those forces, by
  # 1000 (Froude number, rho v^2 / CED, impact overlaps x16, inertial number x32):
  # a mass scaling by 1000, the standard reduction of slow, dense DEM flows,
  # checked against the study's reduction by bench/invariance.py (docs/model.md).
  # The alternative, exponent 2/3 (pull-off force kept, gravity 1), puts the
  # resting overlaps at 0.6 R* (low) and 5 R* (high cohesion): not a contact.
  cohesion_exponent: 1.0
  gravity_factor: 1.0e-3
  # AM (125 GPa) is 250 times stiffer than BC (0.5 GPa); for the paste it is a
  # rigid inclusion either way. Capping AM and wall at 25 times BC's reduced
  # modulus changes the AM-BC contact modulus by 4 % and the BC-wall one by
  # 0.4 %, and lengthens the time step 3.2x (AM no longer sets it alone).
  stiffness_contrast_cap: 25.0
  # Densities are multiplied by this (1 = physical).
  density_factor: 1.0
  notes: >-
    Stiffness divided by 1e6 (the study: 1e3) with CED and gravity scaled alike
    (static groups of the study kept; inertia x1000); AM and wall at most 25x BC's
    modulus; screws cut to the 5 % nearest the die; flood-fed at the screws' cut plane
    under a lid; barrel and die start packed as the case feeds them; a 120 um filament
    tube (the study: 300 um); at most 4 screw revolutions.

geometry:
  lab_parameters: resources/extruder_lab.yaml
  outlet_diameter: 60.0e-6  # the study's scaled outlet (2000 um in the lab)
  # Only the tip-end fraction of the screws nearest the die is modelled: 5 %, the
  # last 0.67 flight turns, where the flood-fed paste is compacted into the die
  # (~4.6e4 particles at a solid fraction of 0.55; 10 % would hold 7.3e4).
  keep_length_fraction: 0.05
  # The filament tube after the die exit, in outlet diameters. 2 (120 um), not the
  # study's 5: the section needs >= 1000 particles, ~90 um of filament at the ~11 per um
  # measured, plus one AM diameter of end margin at each end; no entry length is needed,
  # since over 3.1-4.0 revolutions of case C the bin at the die exit was as dense as the
  # bins down the tube (docs/model.md, "How long the tube must be"). A shorter tube fills
  # sooner (the filament grows ~250 um per revolution).
  filament_length_diameters: 2.0
  min_clearance: 2.0e-6  # screw-screw and screw-barrel, below a BC radius
  resolution: {}

feed:
  # flood: the feeders offer flood_factor times what the screws can take as a packed
  # plug (runplan.conveying_capacity), so the throat stays full and the screws take
  # what they convey; below 1 the screws are starve-fed at that share of their
  # capacity, at the formulation's ratio (docs/model.md, "A starve feed"); metered: a
  # packed free volume arrives in fill_time seconds.
  mode: flood
  flood_factor: 1.0
  # Insertion blocks reach this many AM diameters above their base (inlet_base): the
  # flood feed's layer stays a few diameters deep, not the whole throat.
  inlet_height_am_diameters: 4.0
  # Where the insertion blocks start (simulate/feed_layer.py). above_screws: above the
  # screws' top cones, so the flood pile fills the throat around the cones up to the
  # blocks' top (~2.8e4 particles measured in case C, which only wait there). cut_plane:
  # one insertion margin above the screws' cut plane, beside the cones (cut out of each
  # block), so powder is offered at the channel mouths; the pile's weight stress is 3e-4
  # of the cohesive stress (gravity and CED scaled alike), so the pile above the mouths
  # never pressed powder into the screws. Measured on case C (docs/model.md, "The feed
  # layer, cut"): the same fill level (within 0.017) and die flow, 25 % fewer particles
  # and 25 % less wall time per segment; the lid over the blocks (feed_layer.lid_height)
  # keeps the paste from climbing the turning cones, with the same fill and die flow.
  # Not yet a working feed (measured end to end, 2026-12-19; docs/model.md, "The feed
  # layer does not keep the screws fed"): once the layer under the lid is full, the
  # cohesive BC mostly stays there; cases A-C took almost nothing in after 1-2.5
  # revolutions, and D took in AM it did not extrude.
  inlet_base: cut_plane
  # The crammer over the cut-plane feed (simulate/feed_layer.py crammer): every
  # particle between the cut plane and the lid is pushed down, on top of gravity, so
  # that a full layer (a part-filled one in proportion to its mass; run.json records
  # what each segment's layer pressed) presses on the channel mouths at this many times the paste's
  # tensile strength (Rumpf: packing_fraction x cohesion_criterion.coordination_number
  # x the BC-BC pull-off force / (pi d_BC^2), at the preset's reduction). It stands in
  # for the screws upstream of the cut plane, which lies inside the barrel, 5 % of the
  # screws from their tip. null (no crammer) until the pressure is argued: measured on
  # case C (docs/model.md, "Two feeds tried against it"), 2 leaves the screws unfed as
  # the layer's own weight does, 20 and 100 keep BC entering and compact the paste.
  # Read back through Rumpf's relation, each contact of the pressed layer carries this
  # many pull-off forces; start-up refuses a value whose Hertz overlap at that force
  # passes limits.max_overlap_over_radius (budget.check: at the default's reduction
  # ~790 for the low cohesion set, ~29 for the high one).
  crammer_pressure_over_strength: null
  # Whose strength that multiple is of: a cohesion set's name gives every case the same
  # pressure in pascals, that set's strength times the multiple (one machine pressing
  # two pastes, so the cohesion comparison C/D differs in the paste alone, and the
  # high set's contacts are not pressed 26 times harder: at 100 times the low set's
  # strength, 0.61 Pa, they overlap as the low set's do); null: each case's own set.
  crammer_strength_of: low
  # Hold the fed composition at the formulation (runplan.segment_feed): after each
  # segment, AM's share of the solid volume fed so far is compared with the
  # formulation's; more than this above it, the next segment offers only BC, more
  # than this below, only AM, until the share crosses the formulation (premix and
  # side-by-side feeds; released at the band's edge, the fed share would stay at that
  # edge: held case A took in AM at 0.320, docs/model.md). A sequential feed keeps
  # its cycle (one BC band, then one AM band) and moves the switch to where the
  # cycle's end lands nearest the formulation, each powder projected at its latest
  # segment's intake (a powder not yet offered at the volume the other took in;
  # runplan._held_sequential_feed). The lab's gravimetric feeders deliver the
  # formulation's ratio; a flood feed does not (a BC sphere finds a hole
  # in a full layer where an AM sphere does not: case A's flood feed took in 0-1 AM
  # against 1445-2595 BC a segment once its layer was full; case B's, 1182-4915 BC a
  # BC segment against 62-173 AM an AM segment, docs/model.md). 0.02: well inside the
  # steady state's am_fraction_tolerance (0.05), so the feed alone never moves the
  # outflow out of it. null: the schedule alone.
  hold_formulation_within: null
  packing_fraction: 0.55
  velocity: 0.02  # m/s, downward at insertion, a gentle drop into the throat
  # One insertion batch fills at most this share of the inlet block's open part. 0.2:
  # the cut-plane blocks are ~40 % open (the cones cut out), and at 0.2 their stream
  # still enters at the configured 0.02 m/s (runplan._feed_velocity).
  batch_fill_fraction: 0.2
  # Sequential feeding (case B): segments per BC-then-AM cycle.
  sequential_cycle_segments: 10  # one cycle per screw revolution
  # What a fresh start begins with (a reduction of the filling transient, recorded in
  # run.json under reductions.initial_state). "extruder": barrel and die, less the
  # screws, packed the way the case feeds them (simulate/initial_state.py: premixed for
  # A, bands of one pitch per feeding cycle for B, one powder per screw for C-E), the
  # filament tube empty: an empty extruder spends its first ~1.8 revolutions filling the
  # screws before paste reaches the die (docs/model.md). volume_fraction is the solid
  # fraction of the modelled free volume: the feed's packing (packing_fraction). Each
  # powder sits on a jittered face-centred cubic lattice; side by side (C-E) and in bands
  # (B) they reach it, a premix (A) reaches ~0.43 (a gap is left around every AM sphere;
  # run.json records what was packed). "die_and_filament": a premixed plug of this volume
  # fraction in die and filament (the smoke preset); "none": the study's one pass into
  # an empty extruder.
  prefill: {region: extruder, volume_fraction: 0.55}

simulation:
  rayleigh_fraction: 0.2  # the study: 20 % of the Rayleigh time
  gravity: 9.81
  # Segments and the limit count screw revolutions, so 50 rpm gets ten times the
  # simulated time of 500 rpm for the same number of turns.
  segment_revolutions: 0.1  # per restartable segment
  thermo_per_segment: 5
  max_revolutions: 4.0
  # One rank per case: rule all runs two cases at a time on 2 cores. A case alone
  # (case E's dense extruder, 5.2e4 particles, 8364 steps) ran 1.38 times faster on
  # 2 ranks (processors 1 1 2) than on 1 (docs/model.md, "Cost").
  mpi_ranks: 1
  # The skin only sets how many pairs a step checks and how often the lists are
  # rebuilt, not which contacts exist. Measured on case C's dense extruder (4.4e4
  # particles at 1.2 revolutions, 1672 steps, alone on a core; bench/neighbor.py):
  # 0.5 takes 30 s where 1.0 takes 43 s (x1.45), 0.35 and 0.25 take 30-31 s (the
  # rebuilds then cost what the shorter lists save; BENCHMARKS.md, with more noise:
  # 1.0 x1.40 slower, 0.35 and 0.25 within noise). The earlier 1.0 was chosen on
  # the sparse, fast feeds of an empty extruder, which the packed start no longer has.
  neighbor_skin_bc_diameters: 0.5
  lost_fraction_limit: 0.02  # fail a case losing more than this through walls
  snapshot_every_segments: 1
  # How the extrudate below the die exit is held. hanging: it hangs from the die in the
  # open filament tube, its weight pulling it out. belt: its weight is carried, as the
  # lab's conveyor belt carries the filament it takes away (runplan.filament_support):
  # only the die's push moves it.
  filament_support: hanging

steady_state:
  # Stationary when, over the last `window_segments`, every segment ends with the
  # modelled free volume filled to at least `min_fill_fraction` (solid fraction),
  # and between the two halves the mean fill differs by at most `fill_tolerance`
  # (absolute), the outlet mass flow by at most `flow_tolerance` (relative) and
  # the outlet AM volume fraction by at most `am_fraction_tolerance` (absolute), and
  # the mass fed over the window differs from the mass out by at most
  # `mass_balance_tolerance` of the mass out: a stationary extruder takes in what it
  # extrudes. Without it, case C of 2026-12-19 stopped at 3.1 revolutions while its
  # feed had stopped (4 particles fed, 1580 out in the window): the extruder was
  # draining, slowly enough to keep its fill (-0.011) and outlet flow (+8.5 %) within
  # the other tolerances. Twice the flow tolerance: the fed mass arrives in batches
  # and the content fluctuates, so the balance of a window is noisier than its flow.
  # And the window's outlet AM volume fraction must lie within `am_fraction_tolerance`
  # of the formulation's: fed at the formulation, a stationary extruder extrudes it.
  # Without it, case C under a starve feed of 0.05 (2026-12-22) balanced its mass while
  # extruding ~6 of the 11 AM particles fed a segment: the extruder kept filling with AM.
  # A sequential feed (case B) is judged over whole feeding cycles: each half of its
  # window is rounded up to a whole number of feed.sequential_cycle_segments (20
  # segments, 2 revolutions, here), so that both halves were fed alike and a banded,
  # periodic outlet counts as stationary (simulate/steady_state.py window_segments;
  # snakemake warns at start-up of a case whose window is longer than its run).
  # 0.4: a cohesive paste that fills the channels (its static bed settles at ~0.5).
  min_fill_fraction: 0.4
  fill_tolerance: 0.02
  window_segments: 8
  flow_tolerance: 0.1
  am_fraction_tolerance: 0.05
  min_particles_out: 200
  mass_balance_tolerance: 0.2

section:
  end_margin_diameters: 1.0  # AM diameters cut at each end of the filament section

structure:
  # Partial RDFs from 0.05 to 3 AM diameters (properties.structure.final_rdfs) in this many bins:
  # 0.049 AM diameters (0.1 BC diameter) each: the BC-BC contact peak at one BC
  # diameter spans several bins.
  rdf_bins: 60
  # Lacey mixing-index cells, in AM diameters: a cell of 2 AM diameters holds about
  # 3 AM and 44 BC particles at the formulation's volume fractions and a solid
  # fraction of 0.55, enough to count both types; much larger cells would average
  # the side-by-side streams (cases C-E) away.
  mixing_cell_am_diameters: 2.0

properties:
  # 8 voxels per BC diameter (0.625 um; 16 per AM diameter): the finest grid whose two
  # transport solves fit 2 min and 2 GB for a 60 um x 300 um filament on one core.
  voxels_per_bc_diameter: 8
  # Relative residual at which the transport solves stop. Fluxes come from the
  # dissipation of the computed potential, whose error is quadratic in the
  # potential error: 1e-6 puts tortuosity factors within ~1e-9 of a tight solve
  # (bench/solver.py), far below the voxel-resolution error (~1 %).
  solver_tolerance: 1.0e-6
  # Electrical conductivities (S/m). LFP is a poor electronic conductor
  # (~1e-7 S/m, carbon-free); the BC phase conducts through its carbon
  # nanofibres (percolated CNF/PP composites: ~1-10 S/m).
  conductivity_am: 1.0e-7
  conductivity_bc: 1.0
  # Gaps up to 2 % of r_i + r_j (0.1 um for BC-BC) count as contacts: above the
  # round-off of dumped positions and the small separations of rebounding soft
  # spheres, far below the next-neighbour shell (~ one diameter away).
  contact_tolerance: 0.02
  # Points of the Monte Carlo porosity of the exact spheres: standard error ~1e-3
  # at porosity 0.4 (sqrt(p (1 - p) / n)), beside the voxel porosity.
  monte_carlo_points: 200000
  # Tortuosity factor again at these voxels per BC diameter and Richardson-extrapolated
  # (null: only the resolution above); the extra solves at 4 and 6 are cheap.
  resolution_study: [4, 6, 8]
  # Relative tortuosity-factor error, against the extrapolated value, that the coarsest
  # acceptable resolution (properties JSON: coarsest_within_tolerance) may have.
  resolution_tolerance: 0.05

# The reduction check (docs/model.md, "The invariance check"; rules/invariance.smk):
# targets outside `all` (`snakemake --cores 2 invariance`, `invariance_quick`,
# `invariance_speed`) that write results/invariance/<protocol>/, whatever the preset,
# because they compare the default preset's reductions with the paper preset's. Plugs
# that differ only in their random packing (seed) are pushed through a die at the
# study's reduction (paper preset) and at the default's with other stiffness
# divisors; each comparison (high minus low cohesion; case E's tip speed minus C's)
# is judged against the study's, with its spread over the seeds.
invariance:
  protocols:
    full:
      # Three packings per reduction and cohesion set: the fewest that give a standard
      # deviation over seeds. Seed 0 is the packing of the earlier single-plug checks.
      seeds: [0, 1, 2]
      # Candidate stiffness divisors beside the default's own (always swept): where the
      # earlier sweep (docs/model.md) saw the differences move. Below 1e4 a run costs
      # about as much as the paper run (steps grow as 1/sqrt(divisor)).
      divisors: [1.0e+4, 3.0e+4, 1.0e+5]
    quick:
      # The quick protocol's ~900-particle plug: a few minutes on 2 cores.
      seeds: [0, 1, 2]
      divisors: [1.0e+5]
    test:
      # The test suite's smallest plug (tests/integration/test_comparison_check.py):
      # two seeds, the fewest with a spread, and no candidate beside the default's.
      seeds: [0, 1]
      divisors: []
  speed:
    # The speed comparison: the same plug pushed at the flight-tip speed of slow_case
    # minus at fast_case's (config/cases.tsv: E at 50 rpm, C at 500 rpm; both must have
    # the same cohesion set, which the comparison uses).
    fast_case: C
    slow_case: E
    # Stroke of the speed comparison's runs, a fraction of the protocol's stroke (both
    # speeds alike; recorded in every run): at the study's reduction a run at E's speed
    # takes ten times the steps of C's. 1.0: the cohesion check's stroke, whose C runs it
    # shares; a shorter stroke pushes less paste into the filament section.
    stroke_fraction: 1.0

# What one case may cost, checked before any job from each case's run plan (the
# geometry's dimensions without meshes): `snakemake -n` prints every prediction and
# a case above a ceiling is refused with its prediction and the keys it comes from.
# The one key to change for a cluster: `limits.machine: cluster` (config/paper.yaml
# sets it). Throughputs are the measured ones (README, BENCHMARKS.md).
limits:
  machine: laptop  # which ceilings apply: laptop or cluster
  laptop:
    # ~2 GB of LIGGGHTS memory (~2 kB per particle); at 1.3e6 particle-steps/s each step
    # takes 0.8 s. The default predicts 6.2e4 particles with its feed layer, smoke 8.9e4.
    particles: 1.0e+6
    # About four days of one core at the measured 1.3e6 particle-steps/s of a filled
    # extruder. The default's slowest case (E, 50 rpm, 4 revolutions) predicts 1.0e11;
    # 8 revolutions 2.1e11.
    particle_steps: 5.0e+11
    # About a day at the ~200 steps/s LIGGGHTS ran the smoke cases with a few thousand
    # particles (moving meshes cost per step whatever the particle count); default E 1.7e6.
    steps: 2.0e+7
    # Largest job (LIGGGHTS, or the property solves at ~230 B per voxel): 8 GB, what a
    # 16 GB laptop can give one job. The default predicts ~1000 MB for each.
    memory_mb: 8000
    # ~7 GB at 230 B per voxel; the 300^3 benchmark packing (2.7e7) solves in ~17 s.
    # The default's grid (a 100 um section of the 120 um tube): ~1.3e6.
    voxels: 3.0e+7
    # ~20 min at the measured ~1.2 us per point; the porosity's standard error is then
    # 1.6e-5, far below the voxel error. The default uses 2e5.
    monte_carlo_points: 1.0e+9
  cluster:
    particles: 1.0e+8  # 450 times the paper's 2.2e5, ~200 GB over the ranks
    # The paper's slowest case (E, 50 rpm) to its 50-revolution limit predicts 4.6e14
    # particle-steps and 2.1e9 steps: both pass with a margin; the steady state is
    # expected to stop it far earlier. Beyond that no preset of this study goes.
    particle_steps: 1.0e+15
    steps: 1.0e+10
    memory_mb: 5.0e+5  # a large-memory node (512 GB); the paper requests 30 GB
    voxels: 2.0e+9  # ~460 GB at 230 B per voxel; the paper's grid is 7.8e6
    monte_carlo_points: 1.0e+10  # ~3 h of one core; the paper uses 1e6
  # On every machine (physics, not cost). Hertz contacts and sjkr cohesion assume
  # overlaps far below the reduced radius R* (DEM practice: ~1 %); at half of it the
  # model means nothing. The presets' largest predicted overlaps (BC-BC impacts at
  # the feed speed): 0.21 R* default, 0.44 smoke, 0.013 paper.
  max_overlap_over_radius: 0.5
  # Two particles closing at the fastest predicted speed (flight tip or feed) must not
  # cross the neighbour skin in one step, LIGGGHTS's own criterion (check/timestep/gran:
  # skin over travel > 1). Default 0.023, smoke 0.057.
  max_travel_over_skin: 1.0

figures:
  # Which cases each figure compares (names from the case matrix).
  fig3_mixing: [A, B, C]
  fig4_filling: [C, D]
  fig5_cohesion: [C, D]
  fig6_speed: [C, E]
  fig7_coordination: [C, E]
  movies: true
