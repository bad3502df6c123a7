# fswgen as a pre-commit hook in another repository (an fswgen project: fswgen.toml or [tool.fswgen]):
#   repos:
#     - repo: <fswgen's repository URL>
#       rev: <a tag or commit>
#       hooks: [{id: fswgen-generate-check}, {id: fswgen-verify}]
- id: fswgen-generate-check
  name: fswgen generate --check
  description: the modules in the project's output folder are what its jobs generate
  entry: fswgen generate --check
  language: python
  pass_filenames: false
  files: \.(toml|mod)$
- id: fswgen-verify
  name: fswgen verify
  description: every module in the project's output folder runs bit-exact against the reference model
  entry: fswgen verify
  language: python
  pass_filenames: false
  files: \.(toml|mod)$
