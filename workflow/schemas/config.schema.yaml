$schema: "https://json-schema.org/draft/2020-12/schema"
description: Workflow configuration (config/config.yaml, config/paper.yaml)
type: object
required: [continuum]
properties:
  continuum:
    type: object
    required: [parameters, runs]
    additionalProperties: false
    properties:
      parameters:
        description: "'paper' or the path of a fitted-parameter YAML in the paper_values schema"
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
