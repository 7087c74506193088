"""mgfe: the language tooling engine for MGF 2.0 and MGFE 1.0 scene files.

The pipeline reads top to bottom: `syntax` (text -> lossless tree), `semantics` (tree -> checked
scene), `geometry` (scene -> meshes and watertight confirmation); `lint`, `fmt` and `api` are
thin front ends over them. Importing this package imports nothing else, so front ends only pay
for the stages they use.
"""
