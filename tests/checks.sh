# Result counting for the test scripts: check NAME CONDITION counts a pass or prints FAIL: NAME;
# finish prints "$case_name: P passed, F failed" and exits 0 only without a failure.
fails=0; passes=0
check() { if eval "$2"; then passes=$((passes+1)); else echo "FAIL: $1"; fails=$((fails+1)); fi; }
finish() { echo "${case_name:-$(basename "$0" .sh)}: $passes passed, $fails failed"; [ $fails -eq 0 ]; exit $?; }
