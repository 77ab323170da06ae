# The documentation site: `./run mkdocs build --strict` (the suite builds it so, with every
# warning an error) or `./run mkdocs serve`. MkDocs rather than Sphinx: the pages are the
# same Markdown as the README and config/README.md (included, not copied), and
# mkdocstrings reads the numpydoc docstrings statically (griffe), without importing numba.
site_name: dnekit
site_description: Dental topography on 3D surface meshes, and the ariaDNE robustness study
repo_url: ""
docs_dir: docs
site_dir: site
strict: true
theme:
  name: readthedocs
  navigation_depth: 3
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Your own specimens: specimens.md
  - Commands: commands.md
  - Python: python.md
  - The app: app.md
  - Methods: methods.md
  - The study workflow: workflow.md
  - Configuration: configuration.md
  - The paper and this reproduction: paper.md
  - Diet inference: diet.md
  - Diet with the phylogeny: phylogeny.md
  - Clusters: clusters.md
  - Performance: performance.md
  - Architecture: architecture.md
  - Extending dnekit: extending.md
  - Tests: testing.md
  - API: api.md
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
markdown_extensions:
  - tables
  - admonition
  - toc:
      permalink: true
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 3
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
