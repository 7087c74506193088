# pre-commit hooks provided by this repository (https://pre-commit.com).
- id: mgfe-lint
  name: mgfe-lint
  description: Lint MGF / MGFE scene files.
  entry: mgfe-lint
  language: python
  files: (?i)\.mgfe?$
  # Every file of the commit is checked in one run, so fragments get their includers' context.
  require_serial: true
  args: [--format, concise]
- id: mgfe-lint-fix
  name: mgfe-lint (apply safe fixes)
  description: Lint MGF / MGFE scene files and apply the safe fixes.
  entry: mgfe-lint --fix
  language: python
  files: (?i)\.mgfe?$
  require_serial: true
  args: [--format, concise]
- id: mgfe-fmt
  name: mgfe-fmt
  description: Format MGF / MGFE scene files.
  entry: mgfe-fmt
  language: python
  files: (?i)\.mgfe?$
