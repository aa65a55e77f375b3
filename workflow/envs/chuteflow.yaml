# The software every rule uses, for `snakemake --use-conda`. The default path is
# the project's virtual environment (`make venv`, see environment.md), which has
# exactly these packages; here conda provides Python and pip installs the rest,
# including this repository itself (editable, two levels up from this file).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - "-e ../.."
