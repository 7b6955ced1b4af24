site_name: harness
site_description: A Cessna 172 that lands using nothing but a camera
docs_dir: docs
site_dir: build/site
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Concepts: concepts.md
  - Scenario reference: scenarios.md
  - Python API and plug-ins: plugins.md
  - Stepping and Gymnasium: environment.md
  - Run folders: outputs.md
  - Sweeps: sweeps.md
  - The method: method.md
  - The paper's experiments: results.md
  - Where it departs from the paper: paper-mode.md
  - Landing: landing.md
  - Both axes: lateral.md
  - Faults, bad input and security: faults.md
  - Per-frame cost: performance.md
  - Architecture: architecture.md
  - API reference: api.md
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            heading_level: 2
            members_order: source
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
