#!/usr/bin/env bash
# The generated man page renders and documents the commands and the options of measure.
# usage: man_page_test.sh hemiface.1
set -euo pipefail
page=${1:?usage: man_page_test.sh hemiface.1}
# No hyphenation or justification, and lines joined: a phrase may not be split by the layout.
text=$(MANWIDTH=100 man --nh --nj -l "$page" 2>&1) || { echo "man -l $page failed: $text"; exit 1; }
flat=$(tr -s ' \n' '  ' <<<"$text")
for want in "hemiface - facial asymmetry per video frame" "COMMAND MEASURE" "--detect-upsample" "COMMAND BATCH" \
            "exit codes" "frames.csv" "may not be used commercially"; do
  grep -qF -- "$want" <<<"$flat" || { echo "man page lacks '$want':"; echo "$text" | head -40; exit 1; }
done
echo "man page ok: $(wc -l <<<"$text") lines"
