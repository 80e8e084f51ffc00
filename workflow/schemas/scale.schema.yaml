$schema: "https://json-schema.org/draft/2020-12/schema"
description: "A scale file config/scales/{scale}.yaml: the runs of each setup and their resources."
type: object
additionalProperties: false
required: [idealized]
properties:
  idealized:
    type: object
    additionalProperties: {$ref: "#/$defs/setup"}
  zoom:
    description: "the zoom ICs (workflow/rules/ics.smk; keys of `ics`: solver/ics/build.py
      ZOOM_KEYS, checked by build.check), the job that makes them, the parent run and the
      dark-matter-only check run of each zoom"
    type: object
    additionalProperties: false
    required: [ics, job, parent, check]
    properties:
      ics:
        type: object
        additionalProperties: false
        required: [box_mpc_h, n_parent, seed, z_start, target_m200_msun, refine_r200, factors,
                   search_radius, softening_fraction, B_comoving_gauss, select_factors,
                   select_radii, candidates, m200_tolerance, clean_r200, mask_dilation,
                   merge_radius]
        properties:
          box_mpc_h: {type: number, exclusiveMinimum: 0}
          n_parent: {type: integer, minimum: 8}
          seed: {type: integer, minimum: 0}
          z_start: {type: number, exclusiveMinimum: 0}
          target_m200_msun: {type: number, exclusiveMinimum: 0}
          refine_r200:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            minItems: 1
          factors:
            type: object
            additionalProperties: false
            required: [standard, high]
            properties:
              standard: {type: array, items: {type: integer, minimum: 2}, minItems: 1}
              high: {type: array, items: {type: integer, minimum: 2}, minItems: 1}
          search_radius: {type: number, exclusiveMinimum: 0, maximum: 1}
          softening_fraction: {type: number, exclusiveMinimum: 0}
          B_comoving_gauss: {type: number}
          select_factors: {type: array, items: {type: integer, minimum: 2}}
          select_radii: {type: array, items: {type: number, exclusiveMinimum: 0, maximum: 1}}
          candidates: {type: integer, minimum: 1}
          m200_tolerance: {type: number, exclusiveMinimum: 0, maximum: 1}
          clean_r200: {type: number, exclusiveMinimum: 0}
          mask_dilation: {type: integer, minimum: 0}
          merge_radius: {type: number, exclusiveMinimum: 0, maximum: 1}
      job:
        type: object
        required: [threads, resources]
        properties:
          threads: {type: integer, minimum: 1}
          resources: {$ref: "#/$defs/resources"}
      parent: {$ref: "#/$defs/run"}
      check: {$ref: "#/$defs/run"}
  cosmo:
    description: "the cluster runs (workflow/rules/cosmo.smk): outputs from z_outputs to 0
      (n_outputs + 1, evenly in log10(1 + z)), solver params of every run, per resolution
      threads/resources (and params), the analysis jobs' resources, the slices"
    type: object
    additionalProperties: false
    required: [z_outputs, n_outputs, params, resolutions, analysis, slices, emission]
    properties:
      z_outputs: {type: number, exclusiveMinimum: 0}
      n_outputs: {type: integer, minimum: 1}
      params: {type: object}
      resolutions:
        type: object
        additionalProperties: false
        required: [standard, high]
        properties:
          standard: {$ref: "#/$defs/cosmo_run"}
          high: {$ref: "#/$defs/cosmo_run"}
      analysis: {$ref: "#/$defs/resources"}
      slices:
        type: object
        additionalProperties: false
        required: [pixels, width_kpc]
        properties:
          pixels: {type: integer, minimum: 8}
          width_kpc: {type: number, exclusiveMinimum: 0}
      emission:
        description: "the X-ray and radio maps (sec. 4.3: 256 x 256 pixels over 2.9 Mpc)"
        type: object
        additionalProperties: false
        required: [pixels, width_kpc]
        properties:
          pixels: {type: integer, minimum: 8}
          width_kpc: {type: number, exclusiveMinimum: 0}
$defs:
  cosmo_run:
    type: object
    required: [threads, resources]
    properties:
      params: {type: object}
      threads: {type: integer, minimum: 1}
      resources: {$ref: "#/$defs/resources"}
  resources:
    type: object
    additionalProperties: false
    required: [mem_mb, runtime]
    properties:
      mem_mb: {type: integer, minimum: 1}
      runtime: {type: integer, minimum: 1, description: "minutes"}
  run:
    type: object
    required: [params, threads, resources]
    properties:
      params:
        description: "keys of the solver's parameter file (checked by the solver)"
        type: object
      threads: {type: integer, minimum: 1}
      resources: {$ref: "#/$defs/resources"}
  setup:
    allOf:
      - $ref: "#/$defs/run"
      - properties:
          convergence:
            type: array
            items: {type: integer, minimum: 4}
            uniqueItems: true
          maps:
            description: "SPH-rendered maps of a 2D run (rule mhd_maps): pixels per side over the
              box, and the job's threads and resources (default 1 thread, 2000 MB, 10 min)"
            type: object
            additionalProperties: false
            required: [pixels]
            properties:
              pixels: {type: integer, minimum: 8}
              threads: {type: integer, minimum: 1}
              resources: {$ref: "#/$defs/resources"}
          sweep:
            description: "the sigma sweep's runs of this setup (path level sigma~value, config
              `sweep`): params, threads and resources on top of the setup's"
            type: object
            additionalProperties: false
            properties:
              params: {type: object}
              threads: {type: integer, minimum: 1}
              resources: {type: object}
          levels:
            type: object
            propertyNames: {pattern: "^[A-Za-z_]+~[^/]+$"}
            additionalProperties:
              type: object
              properties:
                params: {type: object}
                threads: {type: integer, minimum: 1}
                resources: {type: object}
