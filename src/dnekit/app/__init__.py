"""Layer 7, app: the local web application (Shiny) behind its guard. `launch` starts it,
`guard` and `uploads` let only its own tab act, `workers` and `jobs` keep the page from
waiting, `page`, `server`, `session`, `files`, `look` and `tables` make what it shows, and
`runs` runs the same commands as the command line."""
