# Hooks run from the project's own environment (pip install -e '.[test]'), so they work offline
# and use the same ruff version and configuration as CI (pyproject.toml).
#   pip install pre-commit && pre-commit install
repos:
  - repo: local
    hooks:
      - id: ruff
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
        require_serial: true
      - id: architecture
        name: import layers, cycles and private names
        entry: python -m pytest -q -p no:cacheprovider tests/test_architecture.py
        language: system
        pass_filenames: false
        files: ^(primitives|planner|simulator)/
