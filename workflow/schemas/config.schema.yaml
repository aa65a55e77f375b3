$schema: "https://json-schema.org/draft/2020-12/schema"
description: Workflow configuration (config/config.yaml, config/paper.yaml)
type: object
required: [dem, continuum, compare]
additionalProperties: false
properties:
  rheometer:
    description: "simple-shear rheometer runs (lammps_inputs/rheometer.in): one per e_n and target inertial number, under one imposed pressure; their steady points feed the fits named in fit.sources"
    type: object
    required: [size, pressure, cases]
    additionalProperties: false
    properties:
      size:
        description: "disks per cell: tiny (64), small (256), large (1024)"
        enum: [tiny, small, large]
      pressure:
        description: imposed normal stress P_yy in rho_p g d (k_n / P must stay >= 1000, the rigid-grain limit)
        type: number
        exclusiveMinimum: 0
      seed:
        description: seed of the random start of every cell
        type: integer
        minimum: 1
        default: 1
      strain:
        description: "each run lasts at least this shear strain (default: rheometer.in's, 40)"
        type: number
        exclusiveMinimum: 0
      t_min:
        description: "... and at least this long, sqrt(d/g) (default: rheometer.in's, 60)"
        type: number
        exclusiveMinimum: 0
      cases:
        type: array
        minItems: 1
        items:
          type: object
          required: [e_n, inertial_numbers]
          additionalProperties: false
          properties:
            e_n:
              description: normal restitution coefficient, in (0, 1]
              type: number
              exclusiveMinimum: 0
              maximum: 1
            inertial_numbers:
              description: target inertial numbers I = gdot d / sqrt(P / rho_p), each in (0, 5]
              type: array
              minItems: 1
              uniqueItems: true
              items: {type: number, exclusiveMinimum: 0, maximum: 5}
  fit:
    description: what the rheology fits of each e_n (results/analysis/en<e>/<size>/fit.yaml) are fitted to
    type: object
    additionalProperties: false
    properties:
      sources:
        description: "points fitted: any of rheometer (the rheometer: section's runs), chute_window (every bulk strip of every report window of the chute cases, windows of low acceleration), chute_steady (each chute case's steady bulk state); absent: the chute cases' steady.csv as before (steady cases, else the last windows of all)"
        type: array
        minItems: 1
        uniqueItems: true
        items: {enum: [rheometer, chute_window, chute_steady]}
  compare:
    description: the continuum scene run beside every DEM case (same angle, e_n, mass, slip)
    type: object
    required: [scene, parameters]
    additionalProperties: false
    properties:
      scene:
        description: a template name in config/scenes/ (without .yaml)
        type: string
        pattern: "^[A-Za-z0-9_]+$"
      parameters:
        description: "'paper' (the paper's tables) or 'dem' (this workflow's own fits, paper where a law could not be fitted)"
        enum: [paper, dem]
      band_samples:
        description: sampled continuum runs per uncertainty band of the DEM comparison (python -m compare band); 0 = no band
        type: integer
        minimum: 0
        default: 0
      slip:
        description: "base slip of the comparison's scenes: dem (the DEM's exponential fit), series (its dense v_slip series itself), none"
        enum: [dem, series, none]
        default: dem
  dem:
    type: object
    required: [size, seed, t_final, report_times, stress, chunks, cases]
    additionalProperties: false
    properties:
      size:
        description: bed size of lammps_inputs (tiny, small, paper)
        enum: [tiny, small, paper]
      engine:
        description: "DEM engine: lammps, or liggghts (the twin decks in lammps_inputs/liggghts/, needs apt-get install liggghts)"
        enum: [lammps, liggghts]
        default: lammps
      seed:
        description: seed of the bed every case runs on (its results sit under results/dem/en<e>/<size>/)
        type: integer
        minimum: 1
      seeds:
        description: "realisations: beds of these seeds besides dem.seed, every angle run on each (results/dem/en<e>/<size>/seed<k>/); each case's steady values are then their ensemble (results/analysis/en<e>/<size>/ensemble/), which the fits use"
        type: array
        items: {type: integer, minimum: 1}
        uniqueItems: true
        default: []
      t_final:
        description: end of each chute run in sqrt(d/g), or auto (a multiple of the case's predicted time to steady state)
        oneOf:
          - {type: number, exclusiveMinimum: 0}
          - {const: auto}
      report_times:
        description: ends of the 60-snapshot dump windows, each in [5.9, t_final], or auto (dem.report_fractions of t_final)
        oneOf:
          - {type: array, minItems: 1, items: {type: number, minimum: 5.9}}
          - {const: auto}
      t_final_factor:
        description: "t_final: auto runs this multiple of the predicted time to steady state"
        type: number
        exclusiveMinimum: 0
      t_final_min:
        description: "t_final: auto never runs shorter, sqrt(d/g)"
        type: number
        exclusiveMinimum: 0
      t_final_cap:
        description: "t_final: auto never runs longer, sqrt(d/g)"
        type: number
        exclusiveMinimum: 0
      report_fractions:
        description: "report_times: auto puts the report times at these fractions of t_final"
        type: array
        minItems: 1
        items: {type: number, exclusiveMinimum: 0, maximum: 1}
      stress: {type: boolean, description: dump the per-atom contact stress}
      chunks: {type: boolean, description: also write LAMMPS's own bin/1d profiles}
      movie:
        description: "a movie of the flow, only when asked: for each angle, a LAMMPS run of the settled bed of e_n from rest to `to` writing a snapshot every `every` from `from` on (results/movie/en<e>/<size>/theta<a>/), rendered to results/movie/en<e>/<size>/theta<a>.mp4 (ffmpeg)"
        type: object
        required: [e_n, angles]
        additionalProperties: false
        properties:
          e_n:
            description: restitution coefficient of the bed
            type: number
            exclusiveMinimum: 0
            maximum: 1
          angles:
            description: inclination angles in degrees, each in (0, 90)
            type: array
            minItems: 1
            items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}
          every: {type: number, exclusiveMinimum: 0, default: 0.5, description: "time between frames, sqrt(d/g)"}
          from: {type: number, minimum: 0, default: 0, description: "time of the first frame, sqrt(d/g)"}
          to: {type: number, exclusiveMinimum: 0, default: 60, description: "time of the last frame and end of the run, sqrt(d/g)"}
      cases:
        type: array
        minItems: 1
        items:
          type: object
          required: [e_n, angles]
          additionalProperties: false
          properties:
            e_n:
              description: normal restitution coefficient, in (0, 1]
              type: number
              exclusiveMinimum: 0
              maximum: 1
            angles:
              description: inclination angles in degrees, each in (0, 90)
              type: array
              minItems: 1
              items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}
            t_final_cap:
              description: "t_final: auto only: this entry's longest run in sqrt(d/g), instead of dem.t_final_cap (a steep case that needs longer than the rest)"
              type: number
              exclusiveMinimum: 0
  continuum:
    type: object
    required: [parameters, runs]
    additionalProperties: false
    properties:
      overrides:
        description: scene keys (dotted) set for every continuum run, e.g. bed.h_min
        type: object
        additionalProperties: {type: [number, string, boolean]}
      parameters:
        description: "'paper', 'dem' (this workflow's own fits) or the path of a fitted-parameter YAML in the paper_values schema"
        type: string
      runs:
        type: array
        minItems: 1
        items:
          type: object
          required: [scene, e_n, angles]
          additionalProperties: false
          properties:
            scene:
              description: a template name in config/scenes/ (without .yaml)
              type: string
              pattern: "^[A-Za-z0-9_]+$"
            e_n:
              description: normal restitution coefficient, in (0, 1]
              type: number
              exclusiveMinimum: 0
              maximum: 1
            angles:
              description: inclination angles in degrees, each in (0, 90)
              type: array
              minItems: 1
              items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 90}
            t_final_cap:
              description: "t_final: auto only: this entry's longest run in sqrt(d/g), instead of dem.t_final_cap (a steep case that needs longer than the rest)"
              type: number
              exclusiveMinimum: 0
