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
  - Architecture: architecture.md
  - Property tables: properties.md
  - epsd3 check: check.md
  - LIGGGHTS commands: commands.md
  - Running LIGGGHTS: liggghts.md
  - The check corpus: check_corpus.md
  - The stepper: stepper.md
  - Writing a scene as a deck: write_deck.md
  - Moving meshes: mesh_motion.md
  - Energy ledger: energy.md
  - Ensembles: ensemble.md
  - Sweeps and calibration: sweep.md
  - Notebook to LIGGGHTS and back: round_trip.md
  - Comparing the rolling models: rolling_models.md
  - Mesh walls: mesh.md
  - Fidelity to LIGGGHTS: fidelity.md
  - Validation report: validation.md
  - Stability at the extremes: stability.md
  - Speed vs accuracy: tradeoff.md
  - Performance: performance.md
  - Mutation testing: mutation.md
  - Testing with epsd3.testing: testing.md
  - Test your implementation against epsd3: conformance.md
  - API reference:
      - Overview: api/index.md
      - Foundations:
          - epsd3.errors: api/errors.md
          - epsd3.validate: api/validate.md
          - epsd3.lexer: api/lexer.md
          - epsd3.cnumber: api/cnumber.md
      - "Layer 1: contact laws":
          - epsd3.laws.base: api/laws.base.md
          - epsd3.laws.registry: api/laws.registry.md
          - epsd3.laws.normal: api/laws.normal.md
          - epsd3.laws.rolling: api/laws.rolling.md
          - epsd3.laws.rolling_cdt: api/laws.rolling_cdt.md
          - epsd3.laws.rolling_epsd2: api/laws.rolling_epsd2.md
          - epsd3.laws.tangential: api/laws.tangential.md
          - epsd3.laws.options: api/laws.options.md
          - epsd3.laws.frame: api/laws.frame.md
      - "Layer 2: material tables":
          - epsd3.material.properties: api/material.properties.md
          - epsd3.material.table: api/material.table.md
          - epsd3.material.requirements: api/material.requirements.md
          - epsd3.material.mixing: api/material.mixing.md
          - epsd3.material.checks: api/material.checks.md
          - epsd3.material.issue: api/material.issue.md
          - epsd3.material.suggest: api/material.suggest.md
          - epsd3.material.liggghts_text: api/material.liggghts_text.md
      - "Layer 3: the DEM stepper":
          - epsd3.dem.checkpoint: api/dem.checkpoint.md
          - epsd3.dem.contacts: api/dem.contacts.md
          - epsd3.dem.domain: api/dem.domain.md
          - epsd3.dem.energy: api/dem.energy.md
          - epsd3.dem.ensemble: api/dem.ensemble.md
          - epsd3.dem.fixes: api/dem.fixes.md
          - epsd3.dem.guard: api/dem.guard.md
          - epsd3.dem.integrate: api/dem.integrate.md
          - epsd3.dem.memory: api/dem.memory.md
          - epsd3.dem.mesh: api/dem.mesh.md
          - epsd3.dem.mesh_contact: api/dem.mesh_contact.md
          - epsd3.dem.mesh_motion: api/dem.mesh_motion.md
          - epsd3.dem.mesh_wall: api/dem.mesh_wall.md
          - epsd3.dem.mesh_transforms: api/dem.mesh_transforms.md
          - epsd3.dem.model: api/dem.model.md
          - epsd3.dem.neighbors: api/dem.neighbors.md
          - epsd3.dem.ordering: api/dem.ordering.md
          - epsd3.dem.particles: api/dem.particles.md
          - epsd3.dem.replica_pairs: api/dem.replica_pairs.md
          - epsd3.dem.simulation: api/dem.simulation.md
          - epsd3.dem.stability: api/dem.stability.md
          - epsd3.dem.stl: api/dem.stl.md
          - epsd3.dem.timestep_advice: api/dem.timestep_advice.md
          - epsd3.dem.timestep_gran: api/dem.timestep_gran.md
          - epsd3.dem.walls: api/dem.walls.md
      - "Layer 4: LIGGGHTS scripts":
          - epsd3.liggghts.deck: api/liggghts.deck.md
          - epsd3.liggghts.dump: api/liggghts.dump.md
          - epsd3.liggghts.dump_read: api/liggghts.dump_read.md
          - epsd3.liggghts.executable: api/liggghts.executable.md
          - epsd3.liggghts.dump_vtk: api/liggghts.dump_vtk.md
          - epsd3.liggghts.dump_mesh: api/liggghts.dump_mesh.md
          - epsd3.liggghts.frontend: api/liggghts.frontend.md
          - epsd3.liggghts.grammar: api/liggghts.grammar.md
          - epsd3.liggghts.grammar.names: api/liggghts.grammar.names.md
          - epsd3.liggghts.grammar.words: api/liggghts.grammar.words.md
          - epsd3.liggghts.grammar.seeds: api/liggghts.grammar.seeds.md
          - epsd3.liggghts.grammar.control: api/liggghts.grammar.control.md
          - epsd3.liggghts.grammar.setup: api/liggghts.grammar.setup.md
          - epsd3.liggghts.grammar.regions: api/liggghts.grammar.regions.md
          - epsd3.liggghts.grammar.atoms: api/liggghts.grammar.atoms.md
          - epsd3.liggghts.grammar.contact: api/liggghts.grammar.contact.md
          - epsd3.liggghts.grammar.fixes: api/liggghts.grammar.fixes.md
          - epsd3.liggghts.grammar.computes: api/liggghts.grammar.computes.md
          - epsd3.liggghts.grammar.output: api/liggghts.grammar.output.md
          - epsd3.liggghts.grammar.dumps: api/liggghts.grammar.dumps.md
          - epsd3.liggghts.grammar.run: api/liggghts.grammar.run.md
          - epsd3.liggghts.script: api/liggghts.script.md
          - epsd3.liggghts.commands: api/liggghts.commands.md
          - epsd3.liggghts.commands.common: api/liggghts.commands.common.md
          - epsd3.liggghts.commands.setup: api/liggghts.commands.setup.md
          - epsd3.liggghts.commands.box: api/liggghts.commands.box.md
          - epsd3.liggghts.commands.read_data: api/liggghts.commands.read_data.md
          - epsd3.liggghts.commands.groups: api/liggghts.commands.groups.md
          - epsd3.liggghts.commands.atoms: api/liggghts.commands.atoms.md
          - epsd3.liggghts.commands.contact: api/liggghts.commands.contact.md
          - epsd3.liggghts.commands.fixes: api/liggghts.commands.fixes.md
          - epsd3.liggghts.commands.fix_print: api/liggghts.commands.fix_print.md
          - epsd3.liggghts.commands.fix_insert: api/liggghts.commands.fix_insert.md
          - epsd3.liggghts.commands.fix_move_mesh: api/liggghts.commands.fix_move_mesh.md
          - epsd3.liggghts.commands.fix_mesh: api/liggghts.commands.fix_mesh.md
          - epsd3.liggghts.commands.run_settings: api/liggghts.commands.run_settings.md
          - epsd3.liggghts.commands.computes: api/liggghts.commands.computes.md
          - epsd3.liggghts.commands.thermo: api/liggghts.commands.thermo.md
          - epsd3.liggghts.commands.dumps: api/liggghts.commands.dumps.md
          - epsd3.liggghts.commands.dump_mesh: api/liggghts.commands.dump_mesh.md
          - epsd3.liggghts.commands.run: api/liggghts.commands.run.md
          - epsd3.liggghts.commands.run_options: api/liggghts.commands.run_options.md
          - epsd3.liggghts.commands.write_data: api/liggghts.commands.write_data.md
          - epsd3.liggghts.write_deck: api/liggghts.write_deck.md
          - epsd3.liggghts.variables: api/liggghts.variables.md
          - epsd3.liggghts.formula: api/liggghts.formula.md
          - epsd3.liggghts.random_numbers: api/liggghts.random_numbers.md
          - epsd3.liggghts.region_core: api/liggghts.region_core.md
          - epsd3.liggghts.regions: api/liggghts.regions.md
          - epsd3.liggghts.formula_random: api/liggghts.formula_random.md
          - epsd3.liggghts.particle_templates: api/liggghts.particle_templates.md
          - epsd3.liggghts.insert_settings: api/liggghts.insert_settings.md
          - epsd3.liggghts.insertion: api/liggghts.insertion.md
          - epsd3.liggghts.insertion_face: api/liggghts.insertion_face.md
          - epsd3.liggghts.insert_stream: api/liggghts.insert_stream.md
          - epsd3.liggghts.region_neighbor_list: api/liggghts.region_neighbor_list.md
          - epsd3.liggghts.formula_parser: api/liggghts.formula_parser.md
          - epsd3.liggghts.formula_tree: api/liggghts.formula_tree.md
          - epsd3.liggghts.formula_math: api/liggghts.formula_math.md
      - "Layer 5: analysis":
          - epsd3.analysis.advice: api/analysis.advice.md
          - epsd3.analysis.analytic: api/analysis.analytic.md
          - epsd3.analysis.calibrate: api/analysis.calibrate.md
          - epsd3.analysis.check: api/analysis.check.md
          - epsd3.analysis.check.properties: api/analysis.check.properties.md
          - epsd3.analysis.check.report: api/analysis.check.report.md
          - epsd3.analysis.check.session: api/analysis.check.session.md
          - epsd3.analysis.compare: api/analysis.compare.md
          - epsd3.analysis.deviation: api/analysis.deviation.md
          - epsd3.analysis.dump_statistics: api/analysis.dump_statistics.md
          - epsd3.analysis.hysteresis: api/analysis.hysteresis.md
          - epsd3.analysis.measure: api/analysis.measure.md
          - epsd3.analysis.scenes: api/analysis.scenes.md
          - epsd3.analysis.script_compare: api/analysis.script_compare.md
          - epsd3.analysis.sweep: api/analysis.sweep.md
          - epsd3.analysis.sweep.deck: api/analysis.sweep.deck.md
          - epsd3.analysis.sweep.deck_ensemble: api/analysis.sweep.deck_ensemble.md
          - epsd3.analysis.sweep.grid: api/analysis.sweep.grid.md
          - epsd3.analysis.sweep.observable: api/analysis.sweep.observable.md
          - epsd3.analysis.sweep.runner: api/analysis.sweep.runner.md
          - epsd3.analysis.sweep.store: api/analysis.sweep.store.md
          - epsd3.analysis.sweep.table: api/analysis.sweep.table.md
          - epsd3.analysis.tradeoff: api/analysis.tradeoff.md
          - epsd3.analysis.tradeoff.analytic: api/analysis.tradeoff.analytic.md
          - epsd3.analysis.tradeoff.observable: api/analysis.tradeoff.observable.md
          - epsd3.analysis.tradeoff.report: api/analysis.tradeoff.report.md
          - epsd3.analysis.tradeoff.runner: api/analysis.tradeoff.runner.md
          - epsd3.analysis.tradeoff.script: api/analysis.tradeoff.script.md
      - "Layer 6: testing":
          - epsd3.testing: api/testing.md
          - epsd3.testing.reference_case: api/testing.reference_case.md
          - epsd3.testing.asserts: api/testing.asserts.md
          - epsd3.testing.columns: api/testing.columns.md
          - epsd3.testing.build: api/testing.build.md
          - epsd3.testing.scene_spec: api/testing.scene_spec.md
          - epsd3.testing.strategies: api/testing.strategies.md
      - "Layer 7: conformance":
          - epsd3.conformance: api/conformance.md
          - epsd3.conformance.adapter: api/conformance.adapter.md
          - epsd3.conformance.plugin: api/conformance.plugin.md
          - epsd3.conformance.rolling: api/conformance.rolling.md
          - epsd3.conformance.stepper: api/conformance.stepper.md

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
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format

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
