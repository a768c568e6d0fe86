#!/usr/bin/env bash
# A two-site session on one machine: site A replays the demo session, site B
# shows A's avatar (UDP renderer packets to 127.0.0.1:47202, WebSocket on
# 127.0.0.1:47302). Prints both sites' status (latency, CPU, drops) after
# SECONDS (default 30) and stops them.
#   service/examples/two_sites.sh [BUILD_DIR] [SECONDS]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
build="$(cd "${1:-$here/../../build}" && pwd)"
seconds="${2:-30}"
cd "$here"
# The pre-shared key: 32 random bytes as hex, never committed.
[ -f psk.hex ] || { head -c 32 /dev/urandom | od -An -tx1 -v | tr -d ' \n' > psk.hex; chmod 600 psk.hex; }
"$build/service/deixisd" site-a.json 2> /tmp/deixisd-a.log & a=$!
"$build/service/deixisd" site-b.json 2> /tmp/deixisd-b.log & b=$!
trap 'kill $a $b 2>/dev/null || true' EXIT
sleep "$seconds"
for s in a b; do
  echo "site $s: $(python3 -c 'import socket,sys; c=socket.socket(socket.AF_UNIX); c.connect(sys.argv[1]); c.sendall(b"{\"cmd\":\"status\"}\n"); print(c.makefile().readline().strip())' /tmp/deixisd-$s.sock)"
done
kill -TERM $a $b
wait $a $b || true
trap - EXIT
