#!/usr/bin/env bash
# HTTP throughput of the read endpoints, by hand (docs/operations.md, "Throughput"):
# starts `endoswarm serve --workers 1` on a fresh database in a temporary
# directory, stores 60 finished experiments of one 1-robot run each (6 robots x
# 1 run for the one read alone), then runs wrk (Debian `wrk`) against
#   GET /api/health                     the server's own floor
#   GET /api/experiments                a 50-item page (the default limit)
#   GET /api/experiments/{id}           one finished experiment with statistics
# at 64 connections (-t2 -c64) and at 256 (-t2 -c256, with latency percentiles).
#   tests/bench/http_throughput.sh [BINARY] [SECONDS]   (default build/release/endoswarm, 10)
# Extra environment: ENDOSWARM_BENCH_REPEAT=N (default 1) repeats each wrk run.
set -euo pipefail
cd "$(dirname "$0")/../.."
binary=${1:-build/release/endoswarm}
seconds=${2:-10}
repeat=${ENDOSWARM_BENCH_REPEAT:-1}
command -v wrk >/dev/null || { echo "http_throughput: needs wrk (apt-get install wrk)" >&2; exit 2; }
[[ -x $binary ]] || { echo "http_throughput: no executable $binary" >&2; exit 2; }

dir=$(mktemp -d)
server_pid=
cleanup() {
  [[ -n $server_pid ]] && kill "$server_pid" 2>/dev/null && wait "$server_pid" 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT

"$binary" serve --port 0 --workers 1 --db "$dir/bench.sqlite" --web-root "$dir/none" \
  >"$dir/server.log" 2>&1 &
server_pid=$!
port=
for _ in $(seq 200); do
  port=$(sed -n 's/.*event=listening .*port=\([0-9]*\).*/\1/p' "$dir/server.log" | head -1)
  [[ -n $port ]] && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$dir/server.log" >&2; exit 1; }
  sleep 0.05
done
[[ -n $port ]] || { echo "http_throughput: the server did not report its port" >&2; exit 1; }
api=http://127.0.0.1:$port

post() {
  curl -sS -f -o /dev/null -X POST "$api/api/experiments" -H 'Content-Type: application/json' -d "$1"
}
for i in $(seq 59); do
  post '{"name":"bench-'"$i"'","scenario":"world1","robot_counts":[1],"runs_per_count":1,"duration_s":5,"checkpoints_s":[5],"seed":'"$i"'}'
done
post '{"name":"bench-one","scenario":"world1","robot_counts":[1,2,3],"runs_per_count":2,"duration_s":5,"checkpoints_s":[2.5,5],"seed":7}'
one=60
for _ in $(seq 1200); do
  curl -sS "$api/api/health" | grep -q '"queue_depth":0,"runs_running":0' && break
  sleep 0.1
done
curl -sS "$api/api/experiments/$one" | grep -q '"status":"succeeded"' ||
  { echo "http_throughput: the experiments did not finish" >&2; exit 1; }
items=$(curl -sS "$api/api/experiments" | grep -o '"runs_total"' | wc -l)
echo "load: $(cut -d' ' -f1-3 /proc/loadavg); page of $items items; $binary"

measure() {  # connections path
  for _ in $(seq "$repeat"); do
    wrk -t2 -c"$1" -d"${seconds}s" --latency "$api$2" >"$dir/wrk.txt"
    local rps p99 timeouts errors
    rps=$(awk '/Requests\/sec/ {print $2}' "$dir/wrk.txt")
    p99=$(awk '$1 == "99%" {print $2}' "$dir/wrk.txt")
    timeouts=$(sed -n 's/.*timeout \([0-9]*\).*/\1/p' "$dir/wrk.txt")
    errors=$(sed -n 's/.*Non-2xx or 3xx responses: \([0-9]*\).*/\1/p' "$dir/wrk.txt")
    printf '%-28s c=%-4s %10s req/s  p99 %-9s timeouts %s  non-2xx %s\n' "$2" "$1" "$rps" "$p99" \
      "${timeouts:-0}" "${errors:-0}"
  done
}
for path in /api/health /api/experiments "/api/experiments/$one"; do
  measure 64 "$path"
  measure 256 "$path"
done
