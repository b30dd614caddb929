#!/bin/sh
# Runs a test in a network namespace of its own (loopback only), where the machine permits it.
#
# The DDS tests give each test its own domain id, but a second test suite running at the same time
# (another build tree, a CI job beside a developer's run) uses the same ids: its processes then join
# this test's mission on loopback, and a test fails on another run's samples. In a namespace of its
# own a test's participants see only the processes it started. Where a new network namespace is not
# permitted (not root, a restricted container) the test runs as before, on the machine's loopback.
# BELIEFGUARD_TEST_SHARED_NETWORK=1 turns the isolation off (e.g. to capture a test with tshark).
if [ "${BELIEFGUARD_TEST_SHARED_NETWORK:-0}" = 1 ] || [ -n "${BELIEFGUARD_TEST_OWN_NETWORK:-}" ]; then
  exec "$@"
fi
if unshare --net true 2>/dev/null; then
  export BELIEFGUARD_TEST_OWN_NETWORK=1
  exec unshare --net -- sh -c 'ip link set lo up || exit 125; exec "$@"' own-network "$@"
fi
echo "own-network.sh: no network namespace of its own (unshare --net not permitted); running on the machine's loopback" >&2
exec "$@"
