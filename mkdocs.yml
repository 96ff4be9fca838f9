# The documentation site: `mkdocs serve` (live preview) or `mkdocs build --strict`
# (what tests/test_docs.py runs). Needs `pip install ".[docs]"`.
site_name: epsd3
site_description: >-
  Reference implementation of the LIGGGHTS rolling_friction epsd3 model (Ai, Chen, Rotter &
  Ooi 2011) with NumPy kernels, a fix property/global registry and a DEM stepper.
docs_dir: docs

# Build helpers that are not pages (the link hook, the docstring extension).
exclude_docs: |
  _mkdocs/*.py
  __pycache__/

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  palette:
    scheme: default

nav:
  - Home: index.md
  - The model: model.md
  - Property tables: properties.md
  - epsd3 check: check.md
  - The check corpus: check_corpus.md
  - The stepper: stepper.md
  - Fidelity to LIGGGHTS: fidelity.md
  - Validation report: validation.md
  - Stability at the extremes: stability.md
  - Speed vs accuracy: tradeoff.md
  - Performance: performance.md
  - Mutation testing: mutation.md
  - API reference:
      - Overview: api/index.md
      - Kernels:
          - epsd3.kernels.rolling: api/kernels.rolling.md
          - epsd3.kernels.normal: api/kernels.normal.md
          - epsd3.kernels.tangential: api/kernels.tangential.md
      - Properties and checks:
          - epsd3.properties: api/properties.md
          - epsd3.check: api/check.md
          - epsd3.errors: api/errors.md
      - Stepper:
          - epsd3.particles: api/particles.md
          - epsd3.walls: api/walls.md
          - epsd3.neighbors: api/neighbors.md
          - epsd3.contacts: api/contacts.md
          - epsd3.model: api/model.md
          - epsd3.integrate: api/integrate.md
          - epsd3.simulation: api/simulation.md
          - epsd3.checkpoint: api/checkpoint.md
          - epsd3.guard: api/guard.md
          - epsd3.memory: api/memory.md
      - Scenes and experiments:
          - epsd3.scenes: api/scenes.md
          - epsd3.hysteresis: api/hysteresis.md
          - epsd3.timestep: api/timestep.md
          - epsd3.tradeoff: api/tradeoff.md
      - Input scripts:
          - epsd3.io.script: api/io.script.md
          - epsd3.io.frontend: api/io.frontend.md
          - epsd3.io.grammar: api/io.grammar.md
          - epsd3.io.liggghts: api/io.liggghts.md
          - epsd3.io.dump: api/io.dump.md
          - epsd3.io.variables: api/io.variables.md

hooks:
  - docs/_mkdocs/hooks.py

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.arithmatex:
      generic: true
  - pymdownx.highlight
  - pymdownx.superfences

extra_javascript:
  - _mkdocs/mathjax.js
  - https://cdn.jsdelivr.net/npm/mathjax@3/es5/tex-mml-chtml.js

validation:
  omitted_files: warn       # a page of docs/ that the nav forgets
  not_found: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: numpy
            extensions:
              - docs/_mkdocs/griffe_rst.py:RstRoles
            show_source: false
            show_root_heading: true
            show_root_toc_entry: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            merge_init_into_class: true
            heading_level: 1
