$schema: "https://json-schema.org/draft/2020-12/schema"
description: values published in the ariaDNE paper (config/paper_values.yaml)
type: object
required: [source, table1, table2, table3]
$defs:
  table:
    description: row name -> column name -> published value, null where not transcribed
    type: object
    additionalProperties:
      type: object
      additionalProperties:
        type: [number, "null"]
properties:
  source: {type: string}
  notes: {type: string}
  table1: {$ref: "#/$defs/table"}
  table2: {$ref: "#/$defs/table"}
  table3: {$ref: "#/$defs/table"}
  not_printed:
    type: array
    items:
      type: object
      required: [cells, reason]
      properties:
        cells: {type: string}
        reason: {type: string}
      additionalProperties: false
additionalProperties: false
