site_name: baldwin
site_description: Evolutionary reinforcement learning in non-stationary robot worlds
repo_name: baldwin
docs_dir: docs
strict: true
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy, search.highlight]
hooks:
  - docs/hooks.py
not_in_nav: |  # tables shipped beside their pages and linked from them
  baldwin-effect/*/*.md
  generalisation/*/*.md
  optimizers/*.md
validation:  # every link problem is a warning, so --strict fails on it (anchors are INFO by default)
  nav:
    omitted_files: warn
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    absolute_links: warn
    unrecognized_links: warn
    anchors: warn
extra_javascript:  # Mermaid, put in the site by docs/hooks.py: Material then fetches it from no CDN
  - assets/javascripts/mermaid.min.js
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            docstring_section_style: table
            merge_init_into_class: true
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_symbol_type_heading: true
            heading_level: 3
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            line_length: 100
            signature_crossrefs: true
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences:
      custom_fences:
        - name: mermaid
          class: mermaid
          format: !!python/name:pymdownx.superfences.fence_code_format
  - pymdownx.highlight
exclude_docs: |
  hooks.py
nav:
  - Home: index.md
  - Tutorials:
      - Reproduce the thesis: tutorials/reproduce.md
      - Evolve a learner for your own task: tutorials/own-task.md
      - Watch a lifetime: tutorials/watch.md
      - Use the Gymnasium environments: tutorials/gymnasium.md
  - How-to guides:
      - Train and compare RL agents (SB3, CleanRL): rl.md
      - Run on a Ray cluster: ray.md
      - Resume and inspect a run directory: howto/runs.md
      - Calibrate the open constants: calibration.md
      - Run evolved learners in ARGoS3: argos.md
      - Write a task, or a new world kind: scenarios.md
      - Add a learner: howto/new-learner.md
  - Reference:
      - Command line: reference/cli.md
      - Scenario TOML keys: reference/scenario-keys.md
      - Python API: reference/api.md
      - Thesis-to-code fidelity map: fidelity.md
      - Assumptions: assumptions.md
      - Guarantees: guarantees.md
      - Glossary: glossary.md
      - The report, table by table: reference/report.md
      - How to cite: cite.md
  - Explanation:
      - The thesis in two pages: explanation/thesis.md
      - "The package's layout": explanation/architecture.md
      - What the project adds: explanation/beyond.md
      - Results of a full reproduction: explanation/results.md
      - "The future work, built and measured": future-work.md
      - "Generalisation: training regimes against overfitting": generalisation.md
      - "Optimizers: CMA-ES and random search against the GA": optimizers.md
      - "The Baldwin effect, measured": baldwin-effect.md
