# The deltaph documentation site: `make docs` (mkdocs build --strict, warnings are errors).
# Pages are Markdown in docs/; the API reference is generated from the docstrings (mkdocstrings,
# inspecting the installed package, so the native module's pyo3 docstrings are read too); the CLI
# reference from deltaph.cli.build_parser() (docs/hooks.py). A new module is one line in
# docs/api.md and one in `nav` below.
site_name: deltaph
site_description: Pick-and-place trajectories for 3-DOF Delta robots (PH-curve door paths, Rust core)
docs_dir: docs
site_dir: site
strict: true
exclude_docs: |
  *.py
hooks:
  - docs/hooks.py
theme:
  name: mkdocs
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - fenced_code
  - admonition
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          options:
            force_inspection: true
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: false
            members_order: source
            show_signature_annotations: false
            separate_signature: true
            merge_init_into_class: true
            filters: ["!^_"]
            heading_level: 2
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts:
      - The door path: concepts/door-path.md
      - Planners: concepts/planners.md
      - Limits and guarantees: concepts/limits.md
      - Dynamics: concepts/dynamics.md
      - Cells: concepts/cells.md
      - Cycles and streaming: concepts/cycles.md
      - Moving belts: concepts/conveyor.md
      - Sizing a line: concepts/line.md
      - The cell in 3-D: concepts/view.md
      - Studies: concepts/studies.md
      - Studies on a Dask cluster: cluster.md
  - Joint conventions: conventions.md
  - Reference:
      - Python API: api.md
      - TOML schema: toml.md
      - Command line: cli.md
  - The paper reproduced: paper.md
  - Benchmarks: benchmarks.md
  - Changelog: changelog.md
