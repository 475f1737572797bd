# The documentation site: pip install -e ".[docs]", then mkdocs build --strict (into site/, git-ignored) or
# mkdocs serve. Sources under docs/; the reference pages cli.md and config.md are written by scripts/docs_reference.py.
site_name: grasprepro
site_description: A reproducibility harness for GR-AttNet (PLoS One 2025), its evidence and its audit
docs_dir: docs
site_dir: site
use_directory_urls: true

theme:
  name: material
  font: false            # the system's fonts: the site loads nothing from elsewhere
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight

markdown_extensions:
  - tables
  - admonition
  - attr_list
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

# Copies of a run's own audit, kept as data beside the page that quotes them: pages reached by links, not the nav.
not_in_nav: |
  audit.md
  *_audit.md

validation:
  nav:
    omitted_files: warn   # any other page missing from the nav fails the strict build
    not_found: warn
    absolute_links: warn
  links:
    not_found: warn
    anchors: warn
    absolute_links: warn
    unrecognized_links: warn

nav:
  - Home: index.md
  - Guides:
      - Reproduce the paper on a GPU cluster: guides/gpu-cluster.md
      - Audit a claim: guides/audit.md
      - Released weights and your own images: guides/released-weights.md
      - Run on a CPU: guides/cpu.md
      - What the CPU preset shows: guides/cpu-preset-results.md
  - Reference:
      - Conventions and protocols: reference/conventions.md
      - Data formats and what is verified: reference/data.md
      - Outputs and their files: reference/outputs.md
      - Provenance: reference/provenance.md
      - Timing: reference/timing.md
      - Simulation: reference/simulation.md
      - Code layout: reference/layout.md
      - Tests and CI: reference/testing.md
      - Command line: reference/cli.md
      - Configuration keys: reference/config.md
  - Measurements:
      - measurements/index.md
      - Figures the guides quote: measurements/figures.md
      - The CPU preset at 2d6924a (AVX-512 EPYC): cpu-preset/README.md
      - The CPU preset in float32, and bf16 against float32: cpu-preset/float32/README.md
      - The CPU preset's tables rendered at 1fb4ff2: cpu-preset/tables-1fb4ff2/README.md
      - The CPU preset at 5ecaca3 (AVX2 EPYC): cpu-preset-avx2-5ecaca3/README.md
      - Choosing the CPU preset's recipe: cpu-preset-avx2/README.md
      - The CPU preset's previous recipe (AMX Xeon): cpu-preset-amx-5fa2e15/README.md
      - The 2-core AVX2 EPYC: cpu-avx2/README.md
      - The 2-core AVX-512 EPYC: cpu-avx512/README.md
      - The CPU preset on a quiet AVX-512 EPYC: cpu-avx512/cpu-preset-quiet/README.md
      - Rehearsals of the paper's presets: rehearsal/README.md
      - Released weights on real Jacquard images: released-weights/README.md
      - The authors' released training logs: released-logs/README.md
      - The Cornell object list: object-list/README.md
      - A sample audit: audit-sample/README.md
      - The paired tests' level: calibration/README.md
      - Forward FLOPs: flops/README.md
      - Same outputs after the package layout: layout-same-outputs/README.md
      - Same outputs after the plan and the moves: plan-same-outputs/README.md
      - Same outputs with loader workers: loader-workers/README.md
      - The site in a browser: site-screenshots/README.md
