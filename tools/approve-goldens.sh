#!/usr/bin/env bash
# Approves golden-image test renders: copies every <name>.actual.png that a failing
# checkGolden() left in the test output dir onto tests/golden/<name>.png, and says what
# it changed. Review the .diff.png files first; see tests/golden/README.md.
#   tools/approve-goldens.sh [-n] [OUT_DIR [GOLDEN_DIR]]
#     -n          dry run: print what would change, copy nothing
#     OUT_DIR     default build/test-output/golden (relative to the repo root)
#     GOLDEN_DIR  default tests/golden
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
dry_run=0
if [ "${1:-}" = "-n" ]; then dry_run=1; shift; fi
out_dir=${1:-$root/build/test-output/golden}
golden_dir=${2:-$root/tests/golden}

if [ ! -d "$out_dir" ]; then
  echo "approve-goldens: no test output in $out_dir (nothing failed, or tests not run)"
  exit 0
fi
shopt -s nullglob
actuals=("$out_dir"/*.actual.png)
if [ "${#actuals[@]}" = 0 ]; then
  echo "approve-goldens: no *.actual.png in $out_dir; goldens are up to date"
  exit 0
fi
[ "$dry_run" = 1 ] || mkdir -p "$golden_dir"
changed=0
for actual in "${actuals[@]}"; do
  name=$(basename "$actual" .actual.png)
  golden="$golden_dir/$name.png"
  if [ ! -f "$golden" ]; then
    action=added
  elif cmp -s "$actual" "$golden"; then
    echo "unchanged: $golden"
    continue
  else
    action=updated
  fi
  echo "$action: $golden  (from $actual)"
  changed=$((changed + 1))
  if [ "$dry_run" = 0 ]; then
    cp "$actual" "$golden"
    # The render is now the golden; leaving the outputs would re-approve it next time.
    rm -f "$actual" "$out_dir/$name.diff.png" "$out_dir/$name.golden.png"
  fi
done
if [ "$dry_run" = 1 ]; then
  echo "approve-goldens: dry run, $changed golden(s) would change"
else
  echo "approve-goldens: $changed golden(s) changed; commit $golden_dir"
fi
