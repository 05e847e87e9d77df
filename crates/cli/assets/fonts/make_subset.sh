#!/usr/bin/env bash
# Regenerates DejaVuSans-subset.ttf (≈25 kB) from Debian's fonts-dejavu-core (DejaVuSans.ttf,
# 760 kB): printable ASCII plus the symbols the plots use (± ° × – − ε ξ Δ λ ² ≤ ≥).
# Needs: apt-get install fonts-dejavu-core; pip install fonttools. Licence: LICENSE-DejaVu.txt.
set -euo pipefail
cd "$(dirname "$0")"
pyftsubset /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf \
  --unicodes="U+0020-007E,U+00B1,U+00B0,U+00D7,U+2013,U+2212,U+03B5,U+03BE,U+0394,U+03BB,U+00B2,U+2264,U+2265" \
  --no-hinting --desubroutinize --output-file=DejaVuSans-subset.ttf
