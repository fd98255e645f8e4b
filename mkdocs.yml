site_name: dempipe
site_description: Scenario files to LAMMPS decks for 2D DEM of PDC single-cutter rock cutting
docs_dir: docs
# built by tests/test_docs.py (`mkdocs build --strict` into a temporary folder), so CI fails on a
# broken page, link or include; `mkdocs serve` shows it locally
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
  - pymdownx.snippets:
      # generated files (benchmarks/*.md, the material files) are included, never retyped;
      # paths are relative to the repository root (where mkdocs.yml is), a missing one fails the build
      base_path: [!relative $config_dir]
      check_paths: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Commands and scenarios: commands.md
  - Architecture: architecture.md
  - Scenes:
      - Specimen: scenes/specimen.md
      - Laboratory tests: scenes/lab-tests.md
      - UCS: scenes/ucs.md
      - Tension: scenes/tension.md
      - Confined compression (CCS): scenes/ccs.md
      - Cutting: scenes/cutting.md
      - Shaking table: scenes/shaking.md
      - Loose sand: scenes/loose-sand.md
      - The moving rock window: moving-window.md
  - Studies:
      - Cutting results as measurements: studies/measurements.md
      - Replicates: studies/replicates.md
      - Convergence: studies/convergence.md
      - E-S diagram: studies/es-diagram.md
      - Designed sweeps: studies/sweep.md
      - The seed's chapter 5 and 6 studies: studies/chapter-5.md
  - Rock:
      - Materials: materials.md
      - Bond models: bond-models.md
      - Flat-joint rocks: flat-joint.md
      - Calibration: calibration.md
      - Validation against the seed: validation.md
  - Running:
      - Run folders: run-folders.md
      - Time step and stability: timestep.md
      - Templates: templates.md
      - Reader formats: readers.md
      - Post-processing: postprocess.md
      - Running on a cluster: cluster.md
  - Benchmarks: benchmarks.md
  - Writing these docs: contributing.md
