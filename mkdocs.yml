# The API site: `make docs` (run by `make test`, warnings are errors) builds it into site/.
site_name: jacomp
site_description: Online Jacobi Compensation of precalculated humanoid and biped trajectories
docs_dir: docs
site_dir: site
strict: true
theme:
  name: mkdocs
nav:
  - Home: index.md
  - Guides:
      - biped17: biped17.md
      - Walking compensation: walking.md
      - Trajectory format: trajectory-format.md
      - Campaigns: trials.md
  - API:
      - The method (Sec. II): api/core.md
      - Errors: api/errors.md
      - Robot models: api/models.md
      - Simulation: api/sim.md
      - Trajectories: api/trajectory.md
      - Analysis: api/analysis.md
      - Walking compensation: api/walking.md
      - Robustness trials: api/trials.md
      - Experiments: api/experiments.md
      - Outputs: api/outputs.md
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_if_no_docstring: true
            filters: ["!^_"]
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true
