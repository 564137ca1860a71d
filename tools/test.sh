#!/usr/bin/env bash
# The test suite: set up, build, run every test; then the same tests once
# more under AddressSanitizer and UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."

# "N passed, N failed" from meson's log of the last run in build dir $1.
tally() {
  local log="$1/meson-logs/testlog.json" p f
  p=$(grep -c '"result": "OK"' "$log" || true)
  f=$(grep -c '"result": "\(FAIL\|TIMEOUT\|ERROR\|UNEXPECTEDPASS\)"' "$log" || true)
  echo "$2: $p passed, $f failed"
}

bash tools/setup.sh build
meson test -C build --print-errorlogs --num-processes 2
tally build tests
if [ "${SKIP_SANITIZE:-0}" != 1 ]; then
  bash tools/setup.sh build-asan -Db_sanitize=address,undefined -Dbuildtype=debugoptimized \
    -Db_lundef=false
  # Leaks inside Mesa's and fontconfig's own caches are theirs, not ours.
  export LSAN_OPTIONS="suppressions=$PWD/tests/lsan.supp:print_suppressions=0"
  export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
  meson test -C build-asan --print-errorlogs --num-processes 2 --timeout-multiplier 4
  tally build-asan sanitized
fi
