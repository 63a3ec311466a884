site_name: fluid-ocp
site_description: Optimal control of a body in an ideal fluid with circulation (Vetchanin & Kilin 2017), on CasADi and IPOPT
docs_dir: docs
site_dir: site
strict: true

theme:
  name: material
  features:
    - navigation.sections
    - content.code.copy
  palette:
    - scheme: default

# docs/hooks.py writes the pages that are read from the code (the problem-file keys from
# problems/spec.py, the command line from cli/main.py's parser, one API page per module, the
# benchmarks page from benchmarks/README.md): they cannot drift from what they describe
hooks:
  - docs/hooks.py
exclude_docs: |
  hooks.py
  griffe_roles.py

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          # fluid_ocp.* is mapped from the top-level folders by pyproject.toml's package-dir;
          # docs/hooks.py lays that mapping out as links under build/docs-src/ (git-ignored)
          paths: [build/docs-src]
          options:
            extensions: [docs/griffe_roles.py:SphinxRoles]   # :func:`x` in a docstring -> `x`
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            merge_init_into_class: true
            show_signature_annotations: false
            separate_signature: true
            heading_level: 2

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - User guide:
      - Getting started: guide/getting-started.md
      - Problem files: guide/problems.md
      - "Problem-file keys (from the schema)": guide/problem-keys.md
      - The command line: guide/cli.md
      - "Command reference (from the parser)": guide/cli-reference.md
      - The engine: guide/engine.md
      - How sure an answer is: guide/how-sure.md
      - When things fail: guide/failures.md
      - "Results as data": guide/results.md
  - Examples: examples.md
  - Model and paper trail:
      - The model: guide/model.md
      - Analytic controls beside optimal ones: guide/analytic.md
      - Notes on the paper's model: model-notes.md
      - Errata of the paper: errata.md
  - Benchmarks: benchmarks.md
  - API reference:
      - Overview: reference/index.md
      - fluid_ocp.ocp: reference/ocp.md
      - fluid_ocp.ocp.options: reference/ocp.options.md
      - fluid_ocp.ocp.solution: reference/ocp.solution.md
      - fluid_ocp.ocp.guess: reference/ocp.guess.md
      - fluid_ocp.ocp.transcriptions: reference/ocp.transcriptions.md
      - fluid_ocp.ocp.solvers: reference/ocp.solvers.md
      - fluid_ocp.ocp.search: reference/ocp.search.md
      - fluid_ocp.problems: reference/problems.md
      - fluid_ocp.problems.solve: reference/problems.solve.md
      - fluid_ocp.problems.sweep: reference/problems.sweep.md
      - fluid_ocp.problems.compare: reference/problems.compare.md
      - fluid_ocp.models: reference/models.md
      - fluid_ocp.models.analytic: reference/models.analytic.md
      - fluid_ocp.cli.plots: reference/cli.plots.md
