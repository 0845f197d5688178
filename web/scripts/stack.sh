# Sourced by scripts/run and scripts/test-web: set up the page (npm ci, stubs, Vite build) and
# start dynremesh-server and the gateway on loopback, stopping both when the caller exits.
#   web_setup                       npm ci (only when package-lock.json changed), stubs, bundle
#   stack_start BIN_DIR LOG_DIR WEB_LISTEN [SAMPLE]...
#                                   sets SERVER_ADDRESS and WEB_URL; both run in the background

web_setup() {
  local web
  web="$(pwd)/web"
  if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
    echo "web: Node.js 20 and npm are needed (node: $(command -v node || echo missing))" >&2
    return 1
  fi
  local stamp="$web/node_modules/.dynremesh-lock"
  if [[ ! -f "$stamp" ]] || ! cmp -s "$web/package-lock.json" "$stamp"; then
    (cd "$web" && npm ci --no-audit --no-fund)
    cp "$web/package-lock.json" "$stamp"
  fi
  (cd "$web" && node scripts/gen.js && npx vite build --logLevel error)
}

# Waits (10 s at most) for a line "PREFIX ADDRESS" in a log; prints ADDRESS.
wait_for_line() {
  local log=$1 pattern=$2 value=""
  for _ in $(seq 1 100); do
    value=$(sed -n "s/^${pattern}//p" "$log" | head -n 1)
    [[ -n "$value" ]] && break
    sleep 0.1
  done
  echo "$value"
}

stack_stop() {
  local pid
  for pid in ${WEB_PID:-} ${SERVER_PID:-}; do
    kill -TERM "$pid" 2>/dev/null || true
  done
  for pid in ${WEB_PID:-} ${SERVER_PID:-}; do
    # Give each 5 s to stop, then insist.
    for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
  done
  WEB_PID="" SERVER_PID=""
}

stack_start() {
  local bin=$1 logs=$2 listen=$3
  shift 3
  local samples=()
  for s in "$@"; do samples+=(--samples "$s"); done
  mkdir -p "$logs"
  trap stack_stop EXIT
  "$bin/dynremesh-server" --listen 127.0.0.1:0 --checkpoint-dir "$logs/checkpoints" \
    --metrics-listen "${DYNREMESH_METRICS_LISTEN:-127.0.0.1:0}" > "$logs/server.log" 2>&1 &
  SERVER_PID=$!
  SERVER_ADDRESS=$(wait_for_line "$logs/server.log" "listening on ")
  if [[ -z "$SERVER_ADDRESS" ]]; then
    echo "dynremesh-server did not start; its log:" >&2
    cat "$logs/server.log" >&2
    return 1
  fi
  node web/gateway/main.js --server "$SERVER_ADDRESS" --listen "$listen" "${samples[@]}" \
    > "$logs/gateway.log" 2>&1 &
  WEB_PID=$!
  WEB_URL=$(wait_for_line "$logs/gateway.log" "gateway listening on " | cut -d' ' -f1)
  if [[ -z "$WEB_URL" ]]; then
    echo "the web gateway did not start; its log:" >&2
    cat "$logs/gateway.log" >&2
    return 1
  fi
}
