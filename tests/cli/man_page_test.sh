#!/usr/bin/env bash
# The generated man page renders and documents the commands and the options of measure.
# usage: man_page_test.sh hemiface.1
set -euo pipefail
page=${1:?usage: man_page_test.sh hemiface.1}
text=$(MANWIDTH=100 man -l "$page" 2>&1) || { echo "man -l $page failed: $text"; exit 1; }
for want in "hemiface - facial asymmetry per video frame" "COMMAND MEASURE" "--detect-upsample" "COMMAND BATCH" \
            "exit codes" "frames.csv" "may not be used commercially"; do
  grep -qF -- "$want" <<<"$text" || { echo "man page lacks '$want':"; echo "$text" | head -40; exit 1; }
done
echo "man page ok: $(wc -l <<<"$text") lines"
