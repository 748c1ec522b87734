# pre-commit: ruff (lint) and ruff-format on the files of each commit, with the settings in
# pyproject.toml. The hooks are local and run the ruff of the environment you commit from
# (`pip install -e '.[dev]'` installs it): no hook repository is cloned, so they work with
# no network access. Set up once per clone:
#
#   .venv/bin/pip install -e '.[dev]'
#   .venv/bin/pre-commit install
#
# and commit with the venv's bin/ on PATH (activate it), since the hooks call `ruff`.
# Run them over everything: `.venv/bin/pre-commit run --all-files`.
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
