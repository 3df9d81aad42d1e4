$schema: "https://json-schema.org/draft/2020-12/schema"
description: Configuration of the extrusion study (SI units). Presets overlay config/config.yaml.
type: object
additionalProperties: false
required: [study, cases, sweeps, formulation, materials, contact, cohesion, reductions, geometry,
           feed, simulation, steady_state, section, structure, properties, invariance, limits,
           figures]
$defs:
  positive: {type: number, exclusiveMinimum: 0}
  nonnegative: {type: number, minimum: 0}
  fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
  pair_values:
    type: object
    additionalProperties: false
    required: [AM-AM, AM-BC, BC-BC, AM-wall, BC-wall, wall-wall]
    properties:
      AM-AM: {type: number}
      AM-BC: {type: number}
      BC-BC: {type: number}
      AM-wall: {type: number}
      BC-wall: {type: number}
      wall-wall: {type: number}
  restitution_pairs:
    allOf:
      - $ref: "#/$defs/pair_values"
      - additionalProperties: {type: number, exclusiveMinimum: 0.05, maximum: 1}
  friction_pairs:
    allOf:
      - $ref: "#/$defs/pair_values"
      - additionalProperties: {type: number, minimum: 0, maximum: 10}
  ced_pairs:
    allOf:
      - $ref: "#/$defs/pair_values"
      - additionalProperties: {type: number, minimum: 0}
  particle:
    type: object
    additionalProperties: false
    required: [diameter, youngs_modulus, poisson_ratio]
    properties:
      diameter: {$ref: "#/$defs/positive"}
      youngs_modulus: {$ref: "#/$defs/positive"}
      poisson_ratio: {type: number, minimum: 0, maximum: 0.5}
  invariance_protocol:
    type: object
    additionalProperties: false
    required: [seeds, divisors]
    properties:
      seeds:
        description: packing seeds (plug realizations); two or more give a spread
        type: array
        minItems: 1
        uniqueItems: true
        items: {type: integer, minimum: 0, maximum: 1000}
      divisors:
        description: candidate stiffness divisors swept beside the default preset's own
        type: array
        uniqueItems: true
        items: {type: number, minimum: 1, maximum: 1.0e+9}
  case_list:
    type: array
    items: {type: string}
  ceilings:
    type: object
    additionalProperties: false
    required: [particles, particle_steps, steps, memory_mb, voxels, monte_carlo_points]
    properties:
      particles: {$ref: "#/$defs/positive"}
      particle_steps: {$ref: "#/$defs/positive"}
      steps: {$ref: "#/$defs/positive"}
      memory_mb: {$ref: "#/$defs/positive"}
      voxels: {$ref: "#/$defs/positive"}
      monte_carlo_points: {$ref: "#/$defs/positive"}
properties:
  study:
    type: object
    additionalProperties: false
    required: [name, preset, seed]
    properties:
      name: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"}
      preset: {type: string, enum: [default, smoke, paper, custom]}
      description: {type: string}
      seed: {type: integer, minimum: 1}
  cases: {type: string}
  sweeps:
    type: array
    items:
      type: object
      additionalProperties: false
      required: [base, parameter, values]
      properties:
        base: {type: string}
        parameter: {type: string, enum: [rpm, cohesion, feeding]}
        values: {type: array, minItems: 1}
  formulation:
    type: object
    additionalProperties: false
    required: [components, am_components]
    properties:
      components:
        type: object
        minProperties: 2
        additionalProperties:
          type: object
          additionalProperties: false
          required: [density, mass_fraction]
          properties:
            density: {$ref: "#/$defs/positive"}
            mass_fraction: {$ref: "#/$defs/fraction"}
      am_components: {type: array, minItems: 1, items: {type: string}}
  materials:
    type: object
    additionalProperties: false
    required: [AM, BC, wall]
    properties:
      AM: {$ref: "#/$defs/particle"}
      BC: {$ref: "#/$defs/particle"}
      wall:
        type: object
        additionalProperties: false
        required: [youngs_modulus, poisson_ratio]
        properties:
          youngs_modulus: {$ref: "#/$defs/positive"}
          poisson_ratio: {type: number, minimum: 0, maximum: 0.5}
  contact:
    type: object
    additionalProperties: false
    required: [restitution, friction, rolling_friction]
    properties:
      restitution: {$ref: "#/$defs/restitution_pairs"}
      friction: {$ref: "#/$defs/friction_pairs"}
      rolling_friction: {$ref: "#/$defs/friction_pairs"}
  cohesion:
    type: object
    minProperties: 1
    propertyNames: {pattern: "^[A-Za-z][A-Za-z0-9_]*$"}
    additionalProperties: {$ref: "#/$defs/ced_pairs"}
  reductions:
    type: object
    additionalProperties: false
    required: [stiffness_divisor, density_factor, gravity_factor, cohesion_exponent,
               stiffness_contrast_cap]
    properties:
      stiffness_divisor: {type: number, minimum: 1}
      density_factor: {type: number, minimum: 1}
      gravity_factor: {type: number, exclusiveMinimum: 0, maximum: 1}
      cohesion_exponent: {type: number, minimum: 0, maximum: 1}
      stiffness_contrast_cap:
        oneOf:
          - {type: "null"}
          - {type: number, minimum: 2}
      notes: {type: string}
  geometry:
    type: object
    additionalProperties: false
    required: [lab_parameters, outlet_diameter, keep_length_fraction, filament_length_diameters,
               min_clearance]
    properties:
      lab_parameters: {type: string}
      outlet_diameter: {$ref: "#/$defs/positive"}
      keep_length_fraction: {$ref: "#/$defs/fraction"}
      filament_length_diameters: {type: number, minimum: 1}
      min_clearance: {$ref: "#/$defs/positive"}
      resolution:
        type: object
        additionalProperties: {type: integer, minimum: 3}
  feed:
    type: object
    additionalProperties: false
    required: [mode, packing_fraction, velocity, batch_fill_fraction, sequential_cycle_segments,
               prefill]
    properties:
      mode: {type: string, enum: [flood, metered]}
      flood_factor: {type: number, minimum: 0.1, maximum: 10}
      inlet_height_am_diameters: {type: number, minimum: 1}
      prefill:
        type: object
        additionalProperties: false
        required: [region, volume_fraction]
        properties:
          region: {type: string, enum: [none, die_and_filament]}
          volume_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.45}
      fill_time: {$ref: "#/$defs/positive"}
      packing_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.74}
      velocity: {$ref: "#/$defs/nonnegative"}
      batch_fill_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.5}
      sequential_cycle_segments: {type: integer, minimum: 2}
  simulation:
    type: object
    additionalProperties: false
    required: [rayleigh_fraction, gravity, segment_revolutions, thermo_per_segment, max_revolutions,
               mpi_ranks,
               neighbor_skin_bc_diameters, lost_fraction_limit, snapshot_every_segments]
    properties:
      rayleigh_fraction: {type: number, exclusiveMinimum: 0, maximum: 1}
      gravity: {$ref: "#/$defs/nonnegative"}
      segment_revolutions: {$ref: "#/$defs/positive"}
      thermo_per_segment: {type: integer, minimum: 1}
      max_revolutions: {$ref: "#/$defs/positive"}
      mpi_ranks: {type: integer, minimum: 1, maximum: 4096}
      neighbor_skin_bc_diameters: {type: number, exclusiveMinimum: 0, maximum: 2}
      lost_fraction_limit: {type: number, minimum: 0, maximum: 1}
      snapshot_every_segments: {type: integer, minimum: 1}
  steady_state:
    type: object
    additionalProperties: false
    required: [window_segments, flow_tolerance, am_fraction_tolerance, min_particles_out,
               min_fill_fraction, fill_tolerance]
    properties:
      min_fill_fraction: {type: number, minimum: 0, maximum: 0.74}
      fill_tolerance: {$ref: "#/$defs/positive"}
      window_segments: {type: integer, minimum: 2}
      flow_tolerance: {$ref: "#/$defs/positive"}
      am_fraction_tolerance: {$ref: "#/$defs/positive"}
      min_particles_out: {type: integer, minimum: 0}
  section:
    type: object
    additionalProperties: false
    required: [end_margin_diameters]
    properties:
      end_margin_diameters: {$ref: "#/$defs/nonnegative"}
  structure:
    type: object
    additionalProperties: false
    required: [rdf_bins, mixing_cell_am_diameters]
    properties:
      rdf_bins: {type: integer, minimum: 5, maximum: 1000}
      mixing_cell_am_diameters: {type: number, exclusiveMinimum: 0, maximum: 100}
  properties:
    type: object
    additionalProperties: false
    required: [voxels_per_bc_diameter, solver_tolerance, conductivity_am, conductivity_bc,
               contact_tolerance, monte_carlo_points, resolution_study, resolution_tolerance]
    properties:
      voxels_per_bc_diameter: {type: number, minimum: 1, maximum: 64}
      solver_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1.0e-3}
      conductivity_am: {$ref: "#/$defs/nonnegative"}
      conductivity_bc: {$ref: "#/$defs/nonnegative"}
      contact_tolerance: {type: number, minimum: 0, maximum: 0.5}
      monte_carlo_points: {type: integer, minimum: 1000}
      resolution_study:
        oneOf:
          - {type: "null"}
          - {type: array, minItems: 2, maxItems: 4, items: {type: number, minimum: 1, maximum: 64}}
      resolution_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1}
  invariance:
    description: >-
      The reduction check (rules/invariance.smk, targets outside `all`): packing seeds and
      candidate stiffness divisors per protocol, and the speed comparison's cases and stroke.
    type: object
    additionalProperties: false
    required: [protocols, speed]
    properties:
      protocols:
        description: One entry per protocol of cathode_dem.invariance.configuration.PROTOCOLS.
        type: object
        additionalProperties: false
        required: [full, quick, test]
        properties:
          full: {$ref: "#/$defs/invariance_protocol"}
          quick: {$ref: "#/$defs/invariance_protocol"}
          test: {$ref: "#/$defs/invariance_protocol"}
      speed:
        type: object
        additionalProperties: false
        required: [fast_case, slow_case, stroke_fraction]
        properties:
          fast_case: {type: string, description: "case whose flight-tip speed is subtracted"}
          slow_case: {type: string, description: "case whose flight-tip speed it is subtracted from"}
          stroke_fraction:
            description: stroke of the speed comparison's runs, as a fraction of the protocol's
            type: number
            exclusiveMinimum: 0
            maximum: 1
  limits:
    type: object
    additionalProperties: false
    required: [machine, laptop, cluster, max_overlap_over_radius, max_travel_over_skin]
    properties:
      machine: {type: string, enum: [laptop, cluster]}
      laptop: {$ref: "#/$defs/ceilings"}
      cluster: {$ref: "#/$defs/ceilings"}
      max_overlap_over_radius: {$ref: "#/$defs/positive"}
      max_travel_over_skin: {$ref: "#/$defs/positive"}
  figures:
    type: object
    additionalProperties: false
    required: [fig3_mixing, fig4_filling, fig5_cohesion, fig6_speed, fig7_coordination, movies]
    properties:
      fig3_mixing: {$ref: "#/$defs/case_list"}
      fig4_filling: {$ref: "#/$defs/case_list"}
      fig5_cohesion: {$ref: "#/$defs/case_list"}
      fig6_speed: {$ref: "#/$defs/case_list"}
      fig7_coordination: {$ref: "#/$defs/case_list"}
      movies: {type: boolean}
