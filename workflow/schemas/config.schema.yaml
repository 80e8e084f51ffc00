$schema: "https://json-schema.org/draft/2020-12/schema"
description: "Keys of config/config.yaml; snakemake.utils.validate fills in the defaults given here."
type: object
additionalProperties: false
properties:
  scale:
    description: "problem size: config/scales/{scale}.yaml"
    type: string
    enum: [ci, laptop, paper]
    default: laptop
  schemes:
    description: "schemes of the paper's Table 1 to run"
    type: array
    items:
      type: string
      enum: [standard, control, constant, cleaned, pm05_cleaned, tp13_cleaned]
    uniqueItems: true
    minItems: 1
    default: [standard, control, constant, cleaned, pm05_cleaned, tp13_cleaned]
  resolutions:
    description: "resolutions of the cluster runs: standard (required) and high (sec. 4.2)"
    type: array
    items:
      type: string
      enum: [standard, high]
    uniqueItems: true
    contains: {const: standard}
    default: [standard, high]
  sigma:
    description: "cleaning parameter sigma of the main runs (eq. 6)"
    type: number
    exclusiveMinimum: 0
    default: 1.0
  sweep:
    description: "the sigma sweep: path level sigma~{value} beneath each run"
    type: object
    additionalProperties: false
    default: {}
    properties:
      sigma:
        type: array
        items: {type: number, exclusiveMinimum: 0}
        uniqueItems: true
        default: [0.2, 0.5, 1.0, 2.0, 5.0]
      setups:
        description: "orszag_tang (the vortex) and cluster (the standard-resolution cluster),
          each with the cleaned scheme"
        type: array
        items: {type: string, enum: [orszag_tang, cluster]}
        uniqueItems: true
        default: [orszag_tang, cluster]
