"""Layer 6, commands: the command line's grammar (`parser`, `parser_prep`, `parser_app`,
`options`, `arguments`) and what the commands do (`actions`, over the batch layer `batch`
that the app and the workflow share). The grammar names each command's action; `dnekit.cli`
binds it."""
