#!/usr/bin/env bash
# nginx as an HTTP cache in front of the rigstream server (the origin), or serving a producer's
# folder on its own: what docs/manifest.md ("Deploying behind a CDN") describes, runnable here.
#
#   tools/nginx-cache.sh [--origin URL] [--port N]      reverse proxy with proxy_cache
#   tools/nginx-cache.sh --static DIR [--port N]        DIR served as files, with the headers
#                                                       each kind of file needs
#   options: --print-config (write the config to stdout and exit), --keep (keep the temp folder)
#
# nginx runs in the foreground as the current user, with its config, pid, logs, temp and cache
# folders in a temp folder, listening on 127.0.0.1 (a free port unless --port). The first line on
# stdout is "nginx: http://127.0.0.1:PORT/ ..."; Ctrl+C / SIGTERM stop nginx and remove the folder.
# Needs Debian's nginx package (tools/setup.sh installs it).
set -euo pipefail

origin="http://127.0.0.1:8080"
port=""
static_dir=""
print_config=0
keep=0
usage() { awk 'NR > 1 && /^#/ { sub(/^# ?/, ""); print; next } NR > 1 { exit }' "$0" >&2; exit 2; }
while [ $# -gt 0 ]; do
  case "$1" in
    --origin) [ $# -ge 2 ] || usage; origin="$2"; shift 2 ;;
    --port) [ $# -ge 2 ] || usage; port="$2"; shift 2 ;;
    --static) [ $# -ge 2 ] || usage; static_dir="$2"; shift 2 ;;
    --print-config) print_config=1; shift ;;
    --keep) keep=1; shift ;;
    -h|--help) usage ;;
    *) echo "nginx-cache: unknown option $1" >&2; usage ;;
  esac
done

nginx_bin="$(command -v nginx || true)"
[ -n "$nginx_bin" ] || nginx_bin=/usr/sbin/nginx
[ -x "$nginx_bin" ] || { echo "nginx-cache: nginx not found: install Debian's nginx package (bash tools/setup.sh)" >&2; exit 1; }

# The origin as host:port (proxy_pass keeps the request path as the client sent it).
if [ -z "$static_dir" ]; then
  [[ "$origin" =~ ^http://([A-Za-z0-9.-]+|\[[0-9a-fA-F:]+\]):([0-9]{1,5})/?$ ]] \
    || { echo "nginx-cache: --origin must be http://HOST:PORT, not $origin" >&2; exit 2; }
  upstream="${BASH_REMATCH[1]}:${BASH_REMATCH[2]}"
else
  [ -d "$static_dir" ] || { echo "nginx-cache: --static $static_dir: not a folder" >&2; exit 2; }
  static_dir="$(cd "$static_dir" && pwd -P)"
  case "$static_dir" in *[\;\{\}\'\"\ ]*) echo "nginx-cache: --static: the path may not contain spaces, quotes, ; or braces" >&2; exit 2 ;; esac
fi
if [ -z "$port" ]; then
  port="$(node -e "const s = require('net').createServer().listen(0, '127.0.0.1', () => { console.log(s.address().port); s.close(); })")"
fi
[[ "$port" =~ ^[0-9]{1,5}$ ]] && [ "$port" -ge 1 ] && [ "$port" -le 65535 ] || { echo "nginx-cache: --port must be 1..65535" >&2; exit 2; }

tmp="$(mktemp -d "${TMPDIR:-/tmp}/rigstream-nginx.XXXXXX")"
mkdir -p "$tmp/cache" "$tmp/temp"

# CORS and nosniff on every answer, errors included (`always`); `add_header` in a location
# replaces the server's, so each location includes this list.
cat > "$tmp/common-headers.conf" <<'EOF'
add_header Access-Control-Allow-Origin "*" always;
add_header Access-Control-Expose-Headers "ETag, Content-Range, Accept-Ranges, Retry-After, X-Cache-Status" always;
add_header X-Content-Type-Options nosniff always;
add_header Cache-Control $error_cache_control always;
EOF

# CORS preflight, answered by nginx itself.
cat > "$tmp/preflight.conf" <<'EOF'
if ($request_method = OPTIONS) {
  add_header Access-Control-Allow-Origin "*" always;
  add_header Access-Control-Allow-Methods "GET, HEAD, OPTIONS" always;
  add_header Access-Control-Allow-Headers "If-None-Match, If-Modified-Since, If-Range, Range, Cache-Control, Last-Event-ID" always;
  add_header Access-Control-Max-Age 86400 always;
  return 204;
}
EOF

user_line=""
if [ "$(id -u)" = 0 ]; then user_line="user $(id -un) $(id -gn);"; fi  # workers stay this user, not nobody

proxy_server() {
  cat <<EOF
  upstream rigstream_origin {
    server $upstream;
    keepalive 32;
  }
  # Segments and manifests: cached as the origin's Cache-Control says (no proxy_cache_valid, no
  # ignored headers): live segments for a year (immutable), a live manifest for its max-age,
  # errors (no-store) never. One origin fetch per missing object however many clients ask
  # (proxy_cache_lock); an expired manifest is revalidated with its ETag (proxy_cache_revalidate)
  # while the others get the copy being updated (use_stale updating).
  proxy_cache_path $tmp/cache levels=1:2 keys_zone=rigstream:16m max_size=2g inactive=30m use_temp_path=off;
  server {
    listen 127.0.0.1:$port;
    proxy_http_version 1.1;
    proxy_set_header Connection "";
    proxy_set_header Host \$http_host;
    proxy_set_header X-Real-IP \$remote_addr;

    location / {
      proxy_pass http://rigstream_origin;
      proxy_cache rigstream;
      proxy_cache_key \$request_uri;
      proxy_cache_lock on;
      proxy_cache_lock_timeout 10s;
      proxy_cache_lock_age 10s;
      proxy_cache_revalidate on;
      proxy_cache_use_stale updating error timeout http_502 http_503 http_504;
      proxy_cache_background_update on;
      add_header X-Cache-Status \$upstream_cache_status always;
    }
    # The push channel (Server-Sent Events): passed through as it comes, held open for long.
    location = /events {
      proxy_pass http://rigstream_origin;
      proxy_cache off;
      proxy_buffering off;
      proxy_read_timeout 1h;
      proxy_send_timeout 1h;
      add_header X-Cache-Status BYPASS always;
    }
    # The origin is down: still an answer a cross-origin player can read, and retry.
    error_page 502 504 = @origin_unreachable;
    location @origin_unreachable {
      add_header Access-Control-Allow-Origin "*" always;
      add_header Cache-Control no-store always;
      add_header Retry-After 1 always;
      return 503 "origin unreachable\n";
    }
  }
EOF
}

static_server() {
  cat <<EOF
  server {
    listen 127.0.0.1:$port;
    root $static_dir;
    etag on;
    charset utf-8;
    charset_types application/json text/plain;

    # Dotfiles and the writers' temp files (manifest.json.tmp) are never served.
    location ~ (/\.|\.tmp$) {
      include $tmp/common-headers.conf;
      return 404;
    }
    # Manifests change while a game is live: a second in any cache, then revalidated (ETag).
    location ~ (^|/)([^/]*\.)?manifest\.json$ {
      include $tmp/preflight.conf;
      include $tmp/common-headers.conf;
      add_header Cache-Control "public, max-age=1";
    }
    # Segments: written once under a new name, never changed (docs/manifest.md, live writers).
    location ~ \.json$ {
      include $tmp/preflight.conf;
      include $tmp/common-headers.conf;
      add_header Cache-Control "public, max-age=31536000, immutable";
    }
    location / {
      include $tmp/preflight.conf;
      include $tmp/common-headers.conf;
      add_header Cache-Control no-cache;
    }
  }
EOF
}

{
  cat <<EOF
$user_line
worker_processes 1;
daemon off;
pid $tmp/nginx.pid;
error_log $tmp/error.log warn;
events { worker_connections 4096; }
http {
  types { application/json json; application/wasm wasm; text/html html; text/javascript js mjs; text/css css;
          text/plain txt bvh; image/png png; image/svg+xml svg; }
  default_type application/octet-stream;
  access_log off;
  sendfile on;
  tcp_nopush on;
  keepalive_requests 100000;
  client_body_temp_path $tmp/temp/client;
  proxy_temp_path $tmp/temp/proxy;
  fastcgi_temp_path $tmp/temp/fastcgi;
  uwsgi_temp_path $tmp/temp/uwsgi;
  scgi_temp_path $tmp/temp/scgi;
  # Errors may be true only for a moment (a segment listed before its upload finished): no cache
  # may keep them.
  map \$status \$error_cache_control { ~^[45] no-store; default ""; }
EOF
  if [ -n "$static_dir" ]; then static_server; else proxy_server; fi
  echo "}"
} > "$tmp/nginx.conf"

if [ $print_config = 1 ]; then cat "$tmp/nginx.conf"; rm -rf "$tmp"; exit 0; fi

nginx_pid=""
cleanup() {
  trap - INT TERM EXIT
  if [ -n "$nginx_pid" ] && kill -0 "$nginx_pid" 2>/dev/null; then
    kill -QUIT "$nginx_pid" 2>/dev/null || true        # graceful: finish the requests in flight
    for _ in $(seq 50); do kill -0 "$nginx_pid" 2>/dev/null || break; sleep 0.1; done
    kill -TERM "$nginx_pid" 2>/dev/null || true
    wait "$nginx_pid" 2>/dev/null || true
  fi
  if [ $keep = 1 ]; then echo "nginx-cache: kept $tmp" >&2; else rm -rf "$tmp"; fi
}
trap cleanup EXIT
trap 'exit 0' INT TERM

"$nginx_bin" -t -q -p "$tmp" -e "$tmp/error.log" -c "$tmp/nginx.conf" 2>"$tmp/check.log" || { cat "$tmp/check.log" >&2; exit 1; }
"$nginx_bin" -p "$tmp" -e "$tmp/error.log" -c "$tmp/nginx.conf" &
nginx_pid=$!
for _ in $(seq 100); do
  if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then break; fi
  kill -0 "$nginx_pid" 2>/dev/null || { cat "$tmp/error.log" >&2; exit 1; }
  sleep 0.05
done
if [ -n "$static_dir" ]; then
  echo "nginx: http://127.0.0.1:$port/ serving $static_dir (config: $tmp/nginx.conf)"
else
  echo "nginx: http://127.0.0.1:$port/ caching $origin (config: $tmp/nginx.conf)"
fi
wait "$nginx_pid"
