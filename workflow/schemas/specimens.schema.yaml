$schema: "https://json-schema.org/draft/2020-12/schema"
description: one row of config/specimens.tsv
type: object
required: [specimen_id, path, genus, diet]
properties:
  specimen_id: {type: string, pattern: "^[A-Za-z0-9_.-]+$"}
  path: {type: string, minLength: 1}
  genus: {type: string, minLength: 1}
  diet: {type: string, enum: [folivore, frugivore, hard-object, insectivore, unknown]}
  source: {type: string}
  notes: {type: string}
