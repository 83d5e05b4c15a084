#!/usr/bin/env bash
# The repository must stand on its own: no file may cite the paper's reading
# notes or the folder they were kept in outside the repository. The
# specification is docs/PAPER.md; cite it as "(docs/PAPER.md, E12)", and
# every erratum cited so must have its section there. Searches every
# tracked file, and untracked files that are not ignored. Exits non-zero
# and says what is wrong when a check fails.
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

# Every erratum that a file cites as "(docs/PAPER.md, E12)" has its anchor
# (<a id="e12"></a>) and its heading ("### E12: ...") in docs/PAPER.md.
spec=docs/PAPER.md
[ -f "$spec" ] || { echo "error: $spec is missing" >&2; exit 1; }
cited="$(git grep --untracked -hoIE 'docs/PAPER\.md(#e|, E)[0-9]+' -- . \
    | grep -oE '[0-9]+$' | sort -un)"
bad=0
for n in $cited; do
    if ! grep -qF "<a id=\"e$n\"></a>" "$spec" || ! grep -qE "^### E$n: " "$spec"; then
        echo "error: E$n is cited but $spec has no anchor e$n with a heading '### E$n: '" >&2
        bad=1
    fi
done
[ "$bad" -eq 0 ] || exit 1
echo "self-contained: no reference to the reading notes outside the repository;" \
    "every cited erratum ($(echo $cited | tr ' ' ',')) has its section in $spec"
