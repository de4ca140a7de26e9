# The geardyn documentation site: `make docs` builds it in strict mode into site/.
# MkDocs with Material and mkdocstrings (docs/architecture.md, "The documentation").
site_name: geardyn
site_description: Nonlinear dynamics of geared rotor-bearing systems
docs_dir: docs
site_dir: site
strict: true
use_directory_urls: false
exclude_docs: |
  _hooks/
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
theme:
  name: material
  font: false            # no web fonts: the site renders offline
  features:
    - navigation.sections
    - navigation.top
    - navigation.indexes
    - search.highlight
    - content.code.copy
  palette:
    primary: blue grey
hooks:
  - docs/_hooks/cli_help.py
  - docs/_hooks/notebooks.py
markdown_extensions:
  - toc:
      permalink: true
  - tables
  - admonition
  - attr_list
  - pymdownx.superfences
  - pymdownx.details
plugins:
  - search
  - mkdocs-jupyter:
      include: ["tutorials/*.py"]
      execute: !ENV [GEARDYN_DOCS_EXECUTE, true]
      allow_errors: false
      cache: false
      include_source: true
      ignore_h1_titles: false
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: numpy
            docstring_section_style: table
            extensions:
              - docs/_hooks/griffe_geardyn.py:ProseTypes
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            heading_level: 2
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - guide/index.md
      - One operating point: guide/simulate.md
      - Sweeps and bifurcation diagrams: guide/sweeps.md
      - Periodic orbits and response curves: guide/periodic.md
      - Harmonic balance: guide/harmonic-balance.md
      - Your own gear train: guide/trains.md
      - Planetary stages and wind-turbine gearboxes: guide/planetary.md
      - Mesh stiffness from gear geometry: guide/geometry.md
      - Outputs, errors and limits: guide/outputs.md
      - The command line: guide/cli.md
  - Tutorials:
      - tutorials/index.md
      - tutorials/seed_pair.py
      - tutorials/two_stage_gearbox.py
      - tutorials/planetary_and_nrel.py
      - tutorials/periodic_orbits.py
      - tutorials/geometry_to_stiffness.py
  - Gear trains and the file format:
      - The gear-train file: systems.md
      - The models as implemented: model.md
      - The NREL 5 MW gearbox: gearboxes.md
      - Finite-element rotors: rotors.md
      - Gear geometry and mesh stiffness: geometry.md
  - Analysis methods: analysis.md
  - Numerics: numerics.md
  - Validation: validation.md
  - Benchmarks: benchmarks.md
  - Architecture: architecture.md
  - API reference:
      - api/index.md
      - api/parameters.md
      - api/simulation.md
      - api/analysis.md
      - api/sweeps.md
      - api/periodic.md
      - api/trains.md
      - api/geometry.md
      - api/rotors.md
      - api/errors.md
