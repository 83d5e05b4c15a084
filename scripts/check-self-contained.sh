#!/usr/bin/env bash
# The repository must stand on its own: no file may cite the paper's reading
# notes or the folder they were kept in outside the repository. The
# specification is docs/PAPER.md; cite it as "(docs/PAPER.md, E12)".
# Searches every tracked file, and untracked files that are not ignored.
# Exits non-zero and lists the offending lines when one is found.
# Run from anywhere: bash scripts/check-self-contained.sh
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

# The patterns are assembled from pieces so that this script does not
# match itself.
n='NOTE'
pattern="shared/pape[r]|\\b${n}S\\b"
if git grep --untracked -nIE "$pattern" -- . ; then
    echo "error: the lines above refer to files outside the repository;" >&2
    echo "cite docs/PAPER.md instead, e.g. (docs/PAPER.md, E12)" >&2
    exit 1
fi
echo "self-contained: no reference to the reading notes outside the repository"
