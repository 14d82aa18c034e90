# pre-commit hooks tasp provides (https://pre-commit.com); usage: docs/ci.md.
- id: tasp-validate
  name: tasp validate
  description: Check tasp manifests and problems; located errors, the commit is refused on any.
  entry: tasp validate
  language: python
  # YAML files under a manifests/ or problems/ folder; set `files:` in your config for others
  files: (^|/)(manifests|problems)/.*\.ya?ml$
  types: [yaml]
