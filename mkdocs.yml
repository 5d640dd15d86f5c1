# The documentation site: `pip install -e ".[docs]"`, then `mkdocs serve` (live) or
# `mkdocs build --strict` (CI: every warning is an error). The API reference is rendered from
# the numpy-style docstrings of python/wiperrs by mkdocstrings.
site_name: wiperrs
site_description: Windscreen-wiper blade contact and lip vibration at design-sweep speed
# Placeholder repository address: the project has no public repository yet.
repo_url: https://github.com/wiperrs/wiperrs
edit_uri: ""
strict: true
hooks:
  - scripts/mkdocs_hooks.py
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Installation: install.md
  - Quick start: quickstart.md
  - User guide:
      - Contact on a screen: guide/contact.md
      - Lip dynamics: guide/dynamics.md
      - Chatter (linear stability): guide/chatter.md
      - Whole wipe cycles: guide/wipe.md
      - Design sweeps: guide/sweeps.md
      - Measured data: guide/measured.md
      - Designs, files and the CLI: guide/designs.md
      - Results, xarray and netCDF: guide/results.md
      - Blade optimisation: guide/optimise.md
  - Physics: physics.md
  - Examples: examples.md
  - API reference:
      - api/index.md
      - Contact: api/contact.md
      - Dynamics: api/dynamics.md
      - Designs and runs: api/design.md
      - Sweeps: api/sweep.md
      - Wipe cycles: api/wipe.md
      - Analysis: api/analysis.md
      - Measured data: api/io.md
      - Chatter: api/chatter.md
      - Blade optimisation: api/optimise.md
      - Reference design: api/reference.md
      - Validity: api/validity.md
      - The paper's study: api/study.md
      - Named cases: api/cases.md
      - Errors: api/errors.md
      - Command line: api/cli.md
  - Changelog: changelog.md
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: numpy
            docstring_section_style: table
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_if_no_docstring: false
            heading_level: 2
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.details
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
extra_javascript:
  - javascripts/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js
