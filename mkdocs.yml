site_name: frisbee-gym
site_description: Reinforcement learning on verified flying-disc physics (Hummel 2003)
repo_name: frisbee-gym
docs_dir: docs
strict: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    - scheme: default
      primary: indigo
      accent: deep orange

nav:
  - Home: index.md
  - Install: install.md
  - Guides:
      - The flight core: physics.md
      - The environments: envs.md
      - The throwing arm: arm.md
      - Identification: identify.md
      - Other RL stacks: rl-stacks.md
  - Results:
      - Training results: results.md
      - Benchmarks: benchmarks.md
  - API reference:
      - frisbee_gym.physics: api/physics.md
      - frisbee_gym.envs: api/envs.md
      - frisbee_gym.arm: api/arm.md
      - frisbee_gym.identify: api/identify.md
      - frisbee_gym.viz: api/viz.md
      - Flight-core contract: api-contract.md

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.details
  - pymdownx.arithmatex:
      generic: true

extra_css:
  - stylesheets/extra.css

hooks:
  - mkdocs_hooks.py

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              # types come from the signatures' hints; a missing hint is the code's business, not the site's
              warn_missing_types: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            merge_init_into_class: true
            show_if_no_docstring: false
            heading_level: 2
