#!/usr/bin/env bash
# GIVEN hil/dbc/lunar_hil.dbc, its CAN FD variant hil/dbc/lunar_hil_fd.dbc and the codec's tables
# WHEN third-party DBC parsers read the DBCs and decode the frames the C++ codec encoded
#   - candied (npm, pinned by package-lock.json, installed into the build tree with npm ci): the
#     classic DBC (candied reads single-digit DLCs only, so not the FD file);
#   - canmatrix (Debian's python3-canmatrix): the classic DBC and the FD DBC
# THEN every message and signal each reads equals the codec's table (can_dbc_tool check [--fd])
# and every signal value each decodes equals the codec's (dbc_check.cjs, dbc_check_canmatrix.py).
# Without node, npm or canmatrix, or when npm ci fails, the test fails: it never skips.
# usage: dbc_agreement_test.sh SRC_DIR DBC FD_DBC WORK_DIR CAN_DBC_TOOL
set -euo pipefail
src=$1 dbc=$2 fd_dbc=$3 work=$4 tool=$5
for cmd in node npm; do
  if ! command -v "$cmd" > /dev/null; then
    echo "dbc_agreement_test: FAIL: $cmd not found (deploy/setup.sh installs nodejs and npm)"
    exit 1
  fi
done
# Debian's interpreter, whatever python3 is first on PATH: canmatrix is its package.
if ! /usr/bin/python3 -c 'import canmatrix.formats' 2> /dev/null; then
  echo "dbc_agreement_test: FAIL: canmatrix not importable by /usr/bin/python3 (deploy/setup.sh installs python3-canmatrix)"
  exit 1
fi
mkdir -p "$work"
rm -f "$work"/frames*.json "$work"/dbc-*.json
cp "$src/package.json" "$src/package-lock.json" "$work/"
if ! (cd "$work" && npm ci --no-audit --no-fund --loglevel=error); then
  echo "dbc_agreement_test: FAIL: npm ci of the DBC parser failed (see above)"
  exit 1
fi
"$tool" frames "$work/frames.json"
"$tool" frames --fd "$work/frames-fd.json"
# Every side runs, whatever the others say, and any failing fails the test.
failed=()
check_tables() {  # name json [--fd]
  if [ ! -s "$2" ]; then
    echo "dbc_agreement_test: FAIL: $1 wrote no JSON"
    failed+=("$1 tables")
    return
  fi
  "$tool" check ${3:+"$3"} "$2" || failed+=("$1 tables")
}
node "$src/dbc_check.cjs" "$work/node_modules" "$dbc" "$work/frames.json" "$work/dbc-candied.json" ||
  failed+=("candied frames")
check_tables "candied (classic)" "$work/dbc-candied.json"
/usr/bin/python3 "$src/dbc_check_canmatrix.py" "$dbc" "$work/frames.json" "$work/dbc-canmatrix.json" ||
  failed+=("canmatrix frames")
check_tables "canmatrix (classic)" "$work/dbc-canmatrix.json"
/usr/bin/python3 "$src/dbc_check_canmatrix.py" "$fd_dbc" "$work/frames-fd.json" "$work/dbc-fd-canmatrix.json" ||
  failed+=("canmatrix FD frames")
check_tables "canmatrix (FD)" "$work/dbc-fd-canmatrix.json" --fd
if [ ${#failed[@]} -ne 0 ]; then
  printf 'dbc_agreement_test: FAIL: %s\n' "${failed[@]}"
  exit 1
fi
echo "dbc_agreement_test: both DBCs, both third-party parsers and the codec agree"
