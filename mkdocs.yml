site_name: mp-ompl
site_description: Robust legged locomotion by planning on motion primitive graphs, in Python
repo_name: mp-ompl
docs_dir: docs
site_dir: site
strict: true

# Data artifacts under docs/ are read by docs/gen_results.py at build time; they are not pages.
# The results pages, the changelog page and the API reference pages are generated at build
# time (mkdocs-gen-files: docs/gen_results.py, docs/gen_reference.py).
exclude_docs: |
  *.parquet
  *.jsonl
  *.txt
  gen_results.py
  gen_reference.py
  campaigns/report.md
  campaigns/screening/

# Internal links to pages or anchors that do not exist are warnings, and --strict fails on them.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.suggest

markdown_extensions:
  - admonition
  - attr_list
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.details
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite
  - pymdownx.arithmatex:
      generic: true

plugins:
  - search
  - gen-files:
      scripts:
        - docs/gen_results.py
        - docs/gen_reference.py
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            # The packages' docstrings document several parameters in one Google-style
            # entry ("low, high: ..."), which griffe reads as one unknown parameter, and
            # a few parameters have no annotation. Until the docstring sweep of issue 39
            # rewrites those entries, these two checks stay off (every other griffe
            # warning fails the build).
            docstring_options:
              warn_unknown_params: false
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            filters: ["!^_"]
            show_if_no_docstring: false
            heading_level: 2

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Commands: cli.md
  - Concepts:
      - The paper mapped to the API: concepts/paper-to-api.md
      - The OMPL encoding: concepts/ompl-encoding.md
      - The certificate's statistics: concepts/certificate.md
      - The executive and its fallbacks: concepts/executive.md
      - The simulated A1 and its primitives: concepts/a1.md
  - Tutorials:
      - Write your own primitive: tutorials/own-primitive.md
      - Add your own robot: tutorials/own-robot.md
      - Identify and validate an S: tutorials/identify-validate.md
      - Run a campaign, locally and on a cluster: tutorials/campaigns.md
      - Compare planners: tutorials/compare-planners.md
      - Replay a run in the browser: tutorials/replay.md
  - Results:
      - results/index.md
      - Campaigns: results/campaigns.md
      - Safe regions of attraction: results/roa.md
      - Hand-overs executed step by step: results/handovers.md
  - Benchmarks: benchmarks.md
  - FAQ: faq.md
  - Changelog: changelog.md
  - API reference:
      - reference/index.md
      - mp_ompl (core): reference/mp_ompl.md
      - mp_ompl.ompl (planning): reference/ompl.md
      - mp_ompl.refine: reference/refine.md
      - mp_ompl.identify: reference/identify.md
      - mp_ompl.campaign: reference/campaign.md
      - robots: reference/robots.md
      - control: reference/control.md
      - sim: reference/sim.md
      - loco: reference/loco.md
